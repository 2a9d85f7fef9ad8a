#!/usr/bin/env bash
# Runs a build command with its whole output in a log file and a progress line on the terminal
# every tenth of the way (from ninja's "[k/N]" counters); on failure the log's end is shown.
#   build-progress.sh <label> <log> <command ...>
set -uo pipefail
label=$1
log=$2
shift 2
mkdir -p "$(dirname "$log")"
start=$(date +%s)
"$@" 2>&1 | tee "$log" | awk -v label="$label" '
  match($0, /^\[[0-9]+\/[0-9]+\]/) {
    split(substr($0, 2, RLENGTH - 2), kn, "/")
    if (kn[2] > 0) {
      d = int(10 * kn[1] / kn[2])
      if (d > shown) { printf "  %s: %3d%% (%d/%d steps)\n", label, 10 * d, kn[1], kn[2]; shown = d; fflush() }
    }
  }'
rc=${PIPESTATUS[0]}
if [ "$rc" -ne 0 ]; then
  tail -n 40 "$log" >&2
  echo "  $label: FAILED after $(( $(date +%s) - start )) s (whole output: $log)" >&2
  exit "$rc"
fi
echo "  $label: done in $(( $(date +%s) - start )) s (output: $log)"
