#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Checks that every relative link in the given Markdown files (default: README.md and
# docs/*.md) resolves in this tree: the file or folder exists, and a #anchor names one of
# its headings (GitHub's slugs: lower case, punctuation dropped, spaces to hyphens).
# Prints each broken link as FILE: TARGET and exits 1 when there is one.
#
#   tools/check_links.sh [FILE.md...]
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -gt 0 ] || set -- README.md docs/*.md

slugs() {  # the anchors of FILE's headings, one a line
  sed -n 's/^#\{1,6\} \(.*\)$/\1/p' "$1" | tr '[:upper:]' '[:lower:]' | sed 's/[^a-z0-9 _-]//g; s/ /-/g'
}

broken=0
for md in "$@"; do
  dir=$(dirname "$md")
  # Inline links [text](target), code spans left out; external and mail links skipped.
  while IFS= read -r target; do
    case $target in http://* | https://* | mailto:*) continue ;; esac
    path=${target%%#*}
    anchor=${target#"$path"}
    anchor=${anchor#\#}
    file=$md
    if [ -n "$path" ]; then
      file=$dir/$path
      if [ ! -e "$file" ]; then
        echo "$md: $target (no such file)"
        broken=1
        continue
      fi
    fi
    if [ -n "$anchor" ] && ! { [ -f "$file" ] && slugs "$file" | grep -qxF -- "$anchor"; }; then
      echo "$md: $target (no such heading)"
      broken=1
    fi
  done < <(sed 's/`[^`]*`//g' "$md" | grep -o '\](\([^)]*\))' | sed 's/^](\(.*\))$/\1/')
done
[ "$broken" = 0 ] && echo "check_links: every relative link in $* resolves"
exit "$broken"
