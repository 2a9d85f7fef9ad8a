#!/bin/sh
# Wire v2 refuses the wrong peers (docs/wire.md, "Wire v2: wired in the tools"): the Linux
# controller runs under key A while a host streams the whole builtin scenario (features, jogs,
# targets, stops) (1) as unauthenticated v1 (--insecure-v1) and (2) under another key B.
# Passes when, both times, the controller accepted no feature and no command (the arm never
# moves: it stays idle, no set-point beyond the synced pose), no session was established, the
# refusals are counted with their reason (v1 frames; the Hello's wrong key id), and the host
# received no status (a wrong peer is shown nothing).
#   run-v2-refused.sh <lieact_stream> <lieact_controller> <key A> <key B>
set -u
stream=$1 ctl=$2 key_a=$3 key_b=$4
dir=$(mktemp -d "${TMPDIR:-/tmp}/lieact-v2-refused.XXXXXX")
trap 'rm -rf "$dir"' EXIT
fail() { echo "run-v2-refused: FAIL: $*"; exit 1; }
value() { awk -v k="$1: " 'index($0, k) == 1 { print substr($0, length(k) + 1); found = 1 } END { if (!found) print -1 }' "$2"; }

run() {  # <name> <host link option ...>
  name=$1; shift
  rm -f "$dir/s"
  "$stream" --link "unix-listen:$dir/s" "$@" --scenario all --sync 2 > "$dir/$name-host.txt" 2>&1 &
  host=$!
  for i in $(seq 50); do [ -S "$dir/s" ] && break; sleep 0.05; done
  timeout 30 "$ctl" --link "unix:$dir/s" --key "$key_a" cycles=420 > "$dir/$name-ctl.txt" 2>&1
  rc=$?
  wait "$host"
  hrc=$?
  echo "--- $name: controller exit $rc, host exit $hrc"
  grep -E "^(state|features_accepted|commands_accepted|stop_requests|v2_|wire)" "$dir/$name-ctl.txt"
  [ "$rc" -eq 0 ] || fail "$name: controller exit $rc"
  [ "$hrc" -ne 0 ] || fail "$name: the host reported success"
  [ "$(value features_accepted "$dir/$name-ctl.txt")" = 0 ] || fail "$name: a feature was accepted"
  [ "$(value commands_accepted "$dir/$name-ctl.txt")" = 0 ] || fail "$name: a command was accepted"
  [ "$(value stop_requests "$dir/$name-ctl.txt")" = 0 ] || fail "$name: a stop was accepted"
  grep -q "^state: idle" "$dir/$name-ctl.txt" || fail "$name: the task left idle"
  [ "$(value v2_sessions "$dir/$name-ctl.txt")" = 0 ] || fail "$name: a session was established"
  [ "$(value v2_sealed "$dir/$name-ctl.txt")" = 0 ] || fail "$name: status went out"
}

run v1 --insecure-v1
n=$(value v2_v1_refused "$dir/v1-ctl.txt")
[ "$n" -ge 100 ] || fail "v1: only $n v1 frames counted as refused"
grep -q "0 B received" "$dir/v1-host.txt" || fail "v1: the host received bytes"

run wrong_key --key "$key_b"
n=$(value "v2_refused[wrong key id]" "$dir/wrong_key-ctl.txt")
[ "$n" -ge 1 ] || fail "wrong key: the Hello was not refused for its key id"
grep -q "did not accept the handshake" "$dir/wrong_key-host.txt" || fail "wrong key: the host did not report the refusal"
echo "run-v2-refused: PASS"
