#!/usr/bin/env bash
# Checks that the `tsao` command lines in the docs' code blocks are not stale: each verb exists,
# and each --option the line names appears in that verb's --help.
# Usage: scripts/check-doc-commands.sh TSAO_BINARY FILE.md...   (ctest: Docs.CommandsMatchTheirHelp)
set -euo pipefail
tsao=$1
shift
status=0
checked=0
verbs=$("$tsao" --help | awk '/^Subcommands:/ {s = 1; next} s && NF {print $1}')
for doc in "$@"; do
  # Lines in ``` blocks that start with `tsao ` or `build/.../tsao `; comments dropped, and a
  # line ending in a backslash joined to the next.
  while IFS= read -r line; do
    verb=$(awk '{print $2}' <<<"$line")
    if ! grep -qx -- "$verb" <<<"$verbs" || ! help=$("$tsao" "$verb" --help 2>&1); then
      echo "$doc: \`tsao $verb\` is not a verb of $tsao: $line" >&2
      status=1
      continue
    fi
    for opt in $(grep -oE -- '--[a-z][a-z-]*' <<<"$line" | sort -u); do
      if ! grep -qE -- "(^|[ ,])$opt([ ,=]|$)" <<<"$help"; then
        echo "$doc: $opt is not an option of \`tsao $verb\` (--help): $line" >&2
        status=1
      fi
    done
    checked=$((checked + 1))
  done < <(awk '/^```/ {b = !b; next}
               b { if (cont) { cur = cur " " $0 } else { cur = $0 }
                   cont = sub(/\\$/, "", cur)
                   if (!cont && cur ~ /^([a-z\/]*\/)?tsao /) { sub(/[ \t]+#.*/, "", cur); print cur } }' "$doc")
done
[[ $status -ne 0 ]] || echo "$checked command lines match their --help"
exit $status
