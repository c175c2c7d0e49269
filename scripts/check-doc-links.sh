#!/usr/bin/env bash
# Checks the relative links of the Markdown files given: each target file exists, and a link to
# a heading (FILE.md#anchor) names a heading of that file, slugged as GitHub does (lower case,
# punctuation dropped, spaces to hyphens).
# Usage: scripts/check-doc-links.sh FILE.md...   (ctest: Docs.LinksResolve)
set -euo pipefail
status=0
checked=0
slugs() {
  grep -E '^#+ ' "$1" | sed -E 's/^#+ //' | tr '[:upper:]' '[:lower:]' | sed -E 's/[^a-z0-9_ -]//g; s/ /-/g'
}
for doc in "$@"; do
  dir=$(dirname "$doc")
  while IFS= read -r link; do
    target=${link%%#*}
    anchor=""
    [[ $link == *"#"* ]] && anchor=${link#*#}
    file="$dir/$target"
    [[ -z $target ]] && file=$doc
    if [[ ! -e $file ]]; then
      echo "$doc: link to $link: no such file ($file)" >&2
      status=1
      continue
    fi
    if [[ -n $anchor && $file == *.md ]] && ! slugs "$file" | grep -qxF -- "$anchor"; then
      echo "$doc: link to $link: $file has no heading with that anchor" >&2
      status=1
    fi
    checked=$((checked + 1))
  done < <(grep -oE '\]\([^) ]+\)' "$doc" | sed -E 's/^\]\(//; s/\)$//' | grep -vE '^(https?|mailto|data):' || true)
done
echo "$checked links checked"
exit $status
