#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Appends one dated section to a results file (docs/results.md): what was run, on which
# commit and host, and the table read from stdin, verbatim. The measuring scripts call
# it when RESULTS=FILE is set (tools/acquire_matrix.sh, tools/track_matrix.sh,
# tools/bench.sh), so that every figure in the file names its command, commit and date.
#
#   tools/append_results.sh [--tee] FILE TITLE COMMAND < TABLE
#
# --tee also copies the table to stdout as it comes, for a script that prints it anyway.
# The commit is `git rev-parse --short HEAD`, marked "+ uncommitted changes" when the
# tracked files differ from it (the results file itself aside, which each run changes).
set -euo pipefail
tee=0
[ "${1:-}" = --tee ] && { tee=1; shift; }
[ $# -eq 3 ] || { echo "usage: $0 [--tee] FILE TITLE COMMAND < TABLE" >&2; exit 2; }
file=$1 title=$2 command=$3
if [ "$tee" = 1 ]; then
  copy=$(mktemp)
  trap 'rm -f "$copy"' EXIT
  tee "$copy"
  table=$(cat "$copy")
else
  table=$(cat)
fi
repo=$(cd "$(dirname "$0")/.." && pwd)
commit=$(git -C "$repo" rev-parse --short HEAD 2>/dev/null || echo "unknown")
pathspec=(.)
case $(realpath -m "$file") in "$repo"/*) pathspec+=(":(exclude)$(realpath -m --relative-to="$repo" "$file")") ;; esac
if [ "$commit" != unknown ] && ! git -C "$repo" diff --quiet HEAD -- "${pathspec[@]}"; then
  commit="$commit + uncommitted changes"
fi
cpu=$(sed -n 's/^model name[[:space:]]*: //p' /proc/cpuinfo 2>/dev/null | head -n 1)
load=$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo "?")
{
  echo
  echo "### $(date -u '+%Y-%m-%d %H:%M UTC'), commit $commit: $title"
  echo
  echo "Command: \`$command\`"
  echo "Host: $(nproc) cores${cpu:+ ($cpu)}, load average $load at the end."
  echo
  echo '```text'
  printf '%s\n' "$table"
  echo '```'
} >>"$file"
echo "${0##*/}: appended \"$title\" to $file" >&2
