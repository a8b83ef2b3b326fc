#!/bin/sh
# The HEC-22 formulas the inlet comparisons use (scripts/hec22.py) against the numbers worked
# in tests/data/hec22_worked_examples.csv (tolerances printed per check); run by make unit and
# make test.
exec /usr/bin/python3 scripts/hec22.py --check
