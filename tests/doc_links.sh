#!/bin/sh
# The documents hold together: every page of docs/ is linked from the README, and every
# relative link or image in README.md, docs/*.md, studies/*/README.md and studies/README.md
# points at a file or folder that exists. Prints each broken link as FILE: TARGET and exits
# 1 if there is any. Run by make unit and make test; run from anywhere.
cd "$(dirname "$0")/.." || exit 2
status=0
for page in docs/*.md; do
    grep -q "(${page})" README.md || { echo "README.md: does not link $page"; status=1; }
done
for f in README.md CHANGELOG.md docs/*.md studies/README.md studies/*/README.md; do
    [ -f "$f" ] || continue
    dir=$(dirname "$f")
    # Markdown links and images [text](target) and <img src="target">, relative ones only
    { grep -oE '\]\([^)#]+' "$f" | sed 's/^](//'; grep -oE '<img src="[^"]+"' "$f" | sed 's/^<img src="//; s/"$//'; } |
        grep -vE '^(https?:|mailto:)' | while IFS= read -r t; do
            [ -e "$dir/$t" ] || echo "$f: broken link $t"
        done
done > "${TMPDIR:-/tmp}/doc_links.$$"
if [ -s "${TMPDIR:-/tmp}/doc_links.$$" ]; then cat "${TMPDIR:-/tmp}/doc_links.$$"; status=1; fi
rm -f "${TMPDIR:-/tmp}/doc_links.$$"

[ "$status" -eq 0 ] && echo "doc links: all resolve"
exit $status
