#!/usr/bin/env bash
# The HIL under host load (docs/hil.md, "Under load"): starts two CPU hogs beside the run
# (busy loops, bounded in time by `timeout` and stopped by their PIDs at the end), then runs the
# HIL command <runs> times in a row; prints one line per run and exits 0 only if all passed.
#   run-loaded.sh <runs> <hil command> [args ...]
# CI runs 2 runs (hil_*_loaded); the check is 10: run-loaded.sh 10 <same command>.
# LIEACT_HIL_LOG_DIR=<dir> keeps each run's full output there (run-<i>.log).
set -u
runs=$1; shift
if ! [[ "$runs" =~ ^[1-9][0-9]*$ ]]; then echo "run-loaded: <runs> must be a positive integer" >&2; exit 2; fi
if [ ! -x "$1" ]; then echo "run-loaded: $1 not found or not executable" >&2; exit 2; fi
bound=$((runs * 1500))  # an M4F run with an instruction-driven clock takes 5-10 min beside the hogs
hogs=()
for _ in 1 2; do
  timeout "$bound" sh -c 'while :; do :; done' &
  hogs+=($!)
done
stop_hogs() { for p in "${hogs[@]}"; do kill "$p" 2>/dev/null; done; wait "${hogs[@]}" 2>/dev/null; }
trap stop_hogs EXIT
passed=0
for i in $(seq 1 "$runs"); do
  log=$(mktemp "${TMPDIR:-/tmp}/lieact-hil-loaded.XXXXXX")
  t0=$(date +%s)
  "$@" >"$log" 2>&1
  rc=$?
  took="$(( $(date +%s) - t0 )) s, load average $(cut -d' ' -f1-3 /proc/loadavg)"
  if [ "$rc" -eq 0 ] && grep -q "lieact_hil: PASS" "$log"; then
    passed=$((passed + 1))
    echo "run-loaded: run $i/$runs PASS ($took)"
  else
    echo "run-loaded: run $i/$runs FAIL (exit $rc; $took)"
    grep -E "FAIL|lieact_hil: (link|error)" "$log" | head -n 20
    # The failed run's whole output (its flood story, the controller's report): CI keeps only
    # a failed run's output, so this is the evidence for whoever reads it.
    echo "run-loaded: run $i's output (at most 400 lines):"
    head -n 400 "$log" | sed 's/^/  | /'
  fi
  # The figures the docs quote (lag, transit, stops), pass or fail.
  grep -E "lieact_hil: (tracking lag end to end|target feature transit)|tracking lag while moving|reaction|controller clock drift" "$log" | sed 's/^/  /'
  if [ -n "${LIEACT_HIL_LOG_DIR:-}" ]; then mkdir -p "$LIEACT_HIL_LOG_DIR" && cp "$log" "$LIEACT_HIL_LOG_DIR/run-$i.log"; fi
  rm -f "$log"
done
echo "run-loaded: $passed of $runs runs passed beside two CPU hogs (load average $(cut -d' ' -f1-3 /proc/loadavg))"
[ "$passed" -eq "$runs" ] && echo "lieact_hil: PASS under load" 
[ "$passed" -eq "$runs" ]
