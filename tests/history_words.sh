#!/bin/sh
# Fails if the tree describes its own history: the README, the docs, the code, the tests, the
# scripts, the scenes, the studies and the benchmark state what is true now; the history
# belongs in CHANGELOG.md alone (not searched). Prints every offending file:line and exits 1
# if there is any. Run by make unit and make test; run from anywhere.
# Usage: tests/history_words.sh [PATH...]   (paths from the repository root; default: all of
# the above)
# Flagged (case-insensitive, as whole words):
#  - references to work sessions, issues, tasks and stops by number, "#N" tracker references
#    (not #include or #define, not colours like #1f77b4 or '#000000', not Markdown headings),
#    "since/until" a session or stop;
#  - the people who did the work (PEOPLE below: "three engineers", "engineers sharing the
#    machine", "co-tenants"; the users, "hydraulic engineers", are not flagged);
#  - branches in git's sense ("git branch", "on the branch", a branch named in quotes);
#  - file names with a _sN tag (e.g. a figure named after the run that drew it).
# This file names the words it looks for, so it is the one file not searched.
cd "$(dirname "$0")/.." || exit 2
self=tests/history_words.sh
PATHS=${*:-README.md docs src include tests scripts runs studies bench Makefile}

WORK='\bsessions? [0-9]|\b(issues?|task) #?[0-9]|\bstop [0-9]'
SINCE='\b(since|until) (session|stop)'
TRACKER='(^|[[:space:](,;[])#[0-9]+([^0-9A-Za-z_]|$)'
PEOPLE='\b(two|three|four|several|other) engineers\b|\bengineers? (sharing|who (did|ran|worked)|working on)|\bco-tenants?\b'
BRANCH='\bgit branch|\bon (the|a|another|this|that|its|my|our|their) branch\b|\bbranch [`"'"'"'][A-Za-z0-9_./-]+[`"'"'"']'

files=$(for p in $PATHS; do [ -e "$p" ] && echo "$p"; done)
[ -n "$files" ] || { echo "history_words.sh: none of $PATHS exists" >&2; exit 2; }
found=$(find $files -path tests/bin -prune -o -type f ! -path "$self" -print |
    LC_ALL=C sort | tr '\n' '\0' |
    xargs -0 grep -nIiE -e "$WORK" -e "$SINCE" -e "$TRACKER" -e "$PEOPLE" -e "$BRANCH" --)
tagged=$(find $files -path tests/bin -prune -o -print | grep -E '_s[0-9]+(\.[^/]*|_[^/]*)?$' |
    LC_ALL=C sort)

status=0
if [ -n "$found" ]; then
    printf '%s\n' "$found"
    status=1
fi
if [ -n "$tagged" ]; then
    printf '%s\n' "$tagged" | while IFS= read -r f; do echo "$f: file name with a _sN tag"; done
    status=1
fi
n=$(printf '%s' "$found" | grep -c '^' )
m=$(printf '%s' "$tagged" | grep -c '^' )
if [ "$status" -ne 0 ]; then
    echo "history words: $n line(s), $m file name(s) (state what is true now; history goes in CHANGELOG.md)"
else
    echo "history words: none"
fi
exit $status
