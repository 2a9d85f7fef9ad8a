#!/usr/bin/env bash
# lieact_hil when its controller dies in the middle of the scenario (issue 14: no host tool ends on
# an uncaught exception): runs the HIL command, waits until the scenario has started (the
# "start pose" line) plus <seconds>, kills the controller (SIGKILL: the Linux controller process
# lieact_hil started, or for a board the QEMU process under its wrapper script, i.e. the board
# dies), and checks that the tool
#   - ends by itself within 60 s with exit status 3 (docs/hil.md: the link was lost or the
#     controller reset or exited during the run),
#   - says so in one line ("link lost during the scenario: ..."),
#   - lists the checks (the failing "link held to the end of the scenario" among them) and
#     writes its report (hil.md) from what it received,
#   - does not abort ("terminate called", a signal exit status).
#   run-killed.sh <seconds> <lieact_hil command ...>     (the script adds --report <tmp dir>)
set -u
delay=$1; shift
log=$(mktemp "${TMPDIR:-/tmp}/lieact-hil-killed.XXXXXX")
report=$(mktemp -d "${TMPDIR:-/tmp}/lieact-hil-killed-report.XXXXXX")
cleanup() { rm -rf "$log" "$report"; }
trap cleanup EXIT
fail() { echo "run-killed: FAIL: $*"; sed 's/^/  | /' "$log" | tail -n 40; exit 1; }
"$@" --report "$report" >"$log" 2>&1 &  # lieact_hil line-buffers its stdout: the start line shows as it happens
hil=$!
for _ in $(seq 1 1200); do  # at most 120 s until the scenario starts
  grep -aq "lieact_hil: start pose" "$log" && break
  kill -0 "$hil" 2>/dev/null || break
  sleep 0.1
done
grep -aq "lieact_hil: start pose" "$log" || fail "the scenario did not start"
sleep "$delay"
ctl=$(pgrep -P "$hil" | head -n 1)
[ -n "$ctl" ] || fail "no controller process under lieact_hil (pid $hil)"
# A board: qemu-run.sh -> timeout -> qemu-system-*; the emulator itself is what dies.
for _ in 1 2 3; do
  c=$(pgrep -P "$ctl" | head -n 1)
  if [ -n "$c" ]; then ctl=$c; else break; fi
done
echo "run-killed: killing the controller ($(ps -o comm= -p "$ctl"), pid $ctl) ${delay} s into the scenario"
kill -KILL "$ctl"
for _ in $(seq 1 600); do kill -0 "$hil" 2>/dev/null || break; sleep 0.1; done
if kill -0 "$hil" 2>/dev/null; then kill -KILL "$hil"; fail "lieact_hil did not end within 60 s of the controller's death"; fi
wait "$hil"
rc=$?
grep -aq "terminate called" "$log" && fail "lieact_hil ended on an uncaught exception"
[ "$rc" -eq 3 ] || fail "exit status $rc, expected 3 (link lost)"
[ "$(grep -ac "lieact_hil: link lost during the scenario" "$log")" -eq 1 ] || fail "no single 'link lost' line"
grep -aq "link held to the end of the scenario" "$log" || fail "the checks do not list the link"
[ -s "$report/hil.md" ] || fail "no report written"
grep -a "lieact_hil: link lost\|lieact_hil: FAIL\|FAIL *link held" "$log"
echo "run-killed: PASS (exit 3, one line, checks and report from what was received)"
