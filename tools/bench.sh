#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# `marionette bench --json` (its keys: docs/design.md, "Bench keys"), printed as it
# comes. RESULTS=FILE (e.g. docs/results.md) also appends the keys to FILE, one a line,
# as a section with the date and commit (tools/append_results.sh).
#
#   tools/bench.sh
# MARIONETTE_BIN=path (from where the script is called) runs another build of the CLI.
set -euo pipefail
COMMAND="${MARIONETTE_BIN:+MARIONETTE_BIN=$MARIONETTE_BIN }tools/bench.sh"
[ -n "${MARIONETTE_BIN:-}" ] && MARIONETTE_BIN=$(realpath "$MARIONETTE_BIN")
[ -n "${RESULTS:-}" ] && RESULTS=$(realpath -m "$RESULTS")
cd "$(dirname "$0")/.."
BIN=${MARIONETTE_BIN:-build/bin/marionette}
[ -x "$BIN" ] || { echo "bench: build first ($BIN is missing)" >&2; exit 1; }

json=$("$BIN" bench --json)
printf '%s\n' "$json"
if [ -n "${RESULTS:-}" ]; then
  # The object is flat ({"key":number,...}): one "key  value" line per key, in its order.
  printf '%s\n' "$json" | tr -d '{}' | tr ',' '\n' | sed 's/^"\([^"]*\)":/\1 /' |
    awk '{printf "%-32s %s\n", $1, $2}' |
    tools/append_results.sh "$RESULTS" "marionette bench --json" "$COMMAND"
fi
