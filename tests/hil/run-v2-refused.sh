#!/bin/sh
# Wire v2 refuses the wrong peers and the wrong frames (docs/wire.md, "Wired in the tools"): the
# controller (the Linux process, or the M4F image under QEMU with UART0 on the host's unix
# socket) runs under key A while a host streams the whole builtin scenario (features, jogs,
# targets, stops)
#   (1) as unauthenticated v1 (--insecure-v1) and (2) under another key B: both times the
#       controller accepts no feature and no command (the arm never moves: it stays idle), no
#       session is established, the refusals are counted with their reason (v1 frames; the
#       Hello's wrong key id), and the host receives no status (a wrong peer is shown nothing);
#   (3) under key A with --attack: a forged stop, a replayed and a reordered heartbeat before
#       the short scenario "stale" (no stop, no malformed frame): each refused and counted by
#       reason (bad tag, replayed, reordered), the forged stop never honoured (no stop
#       request), the genuine heartbeats accepted, and the refusals visible in the status frames
#       the host received (link_errors >= 3 in the first quarter of them).
#   (4) under key A, one heartbeat and then silence: the deadman's protective stop "link lost"
#       500 ms after it, timed in the status stream.
#   run-v2-refused.sh <lieact_stream> <key A> <key B> linux <lieact_controller>
#   run-v2-refused.sh <lieact_stream> <key A> <key B> m4f <qemu-run.sh> <lieact_controller.elf>
set -u
stream=$1 key_a=$2 key_b=$3 board=$4 ctl=$5 image=${6:-}
dir=$(mktemp -d "${TMPDIR:-/tmp}/lieact-v2-refused.XXXXXX")
trap 'rm -rf "$dir"' EXIT
fail() { echo "run-v2-refused: FAIL: $*"; exit 1; }
value() { awk -v k="$1: " 'index($0, k) == 1 { print substr($0, length(k) + 1); found = 1 } END { if (!found) print -1 }' "$2"; }

controller() {  # <cycles>: the controller under key A on $dir/s, its output on stdout
  if [ "$board" = m4f ]; then
    # overrun_stop=1000000: an emulated board on a loaded host misses its period (seen under a
    # parallel build), and a late-cycle stop is the machine's doing, not the input's; these
    # runs are about what the controller accepts, so the stop is kept out of them.
    LIEACT_QEMU_UART="unix:$dir/s" LIEACT_QEMU_TIMEOUT=60 "$ctl" mps2-an386 "$image" "cycles=$1" "key=$key_a" \
      "boot=$key_a.boot" overrun_stop=1000000
  else
    timeout 30 "$ctl" --link "unix:$dir/s" --key "$key_a" "cycles=$1"
  fi
}

run() {  # <name> <cycles> <scenario> <host link option ...>
  name=$1 cycles=$2 scenario=$3
  shift 3
  rm -f "$dir/s"
  "$stream" --link "unix-listen:$dir/s" "$@" --scenario "$scenario" --sync 2 --csv "$dir/$name-status.csv" \
    > "$dir/$name-host.txt" 2>&1 &
  host=$!
  for i in $(seq 50); do [ -S "$dir/s" ] && break; sleep 0.05; done
  controller "$cycles" > "$dir/$name-ctl.txt" 2>&1
  rc=$?
  wait "$host"
  hrc=$?
  echo "--- $name: controller exit $rc, host exit $hrc"
  grep -E "^(state|features_accepted|commands_accepted|stop_requests|v2_|wire)" "$dir/$name-ctl.txt"
  [ "$rc" -eq 0 ] || { cat "$dir/$name-ctl.txt" "$dir/$name-host.txt"; fail "$name: controller exit $rc"; }
}

refused() {  # <name>: nothing of the host was accepted, nothing shown to it
  f="$dir/$1-ctl.txt"
  [ "$hrc" -ne 0 ] || fail "$1: the host reported success"
  [ "$(value features_accepted "$f")" = 0 ] || fail "$1: a feature was accepted"
  [ "$(value commands_accepted "$f")" = 0 ] || fail "$1: a command was accepted"
  [ "$(value stop_requests "$f")" = 0 ] || fail "$1: a stop was accepted"
  grep -q "^state: idle" "$f" || fail "$1: the task left idle"  # the host moved nothing
  [ "$(value v2_sessions "$f")" = 0 ] || fail "$1: a session was established"
  [ "$(value v2_sealed "$f")" = 0 ] || fail "$1: status went out"
}

run v1 420 all --insecure-v1
refused v1
n=$(value v2_v1_refused "$dir/v1-ctl.txt")
[ "$n" -ge 100 ] || fail "v1: only $n v1 frames counted as refused"
grep -q "0 B received" "$dir/v1-host.txt" || fail "v1: the host received bytes"

run wrong_key 420 all --key "$key_b"
refused wrong_key
n=$(value "v2_refused[wrong key id]" "$dir/wrong_key-ctl.txt")
[ "$n" -ge 1 ] || fail "wrong key: the Hello was not refused for its key id"
grep -q "did not accept the handshake" "$dir/wrong_key-host.txt" || fail "wrong key: the host did not report the refusal"

run attack 420 stale --key "$key_a" --attack --linger-ms 2000
f="$dir/attack-ctl.txt"
grep -q "attacks sent: forged 1, replayed 1, reordered 1" "$dir/attack-host.txt" || fail "attack: the host sent no attacks"
[ "$(value v2_sessions "$f")" = 1 ] || fail "attack: not exactly one session"
for r in "bad tag" replayed reordered; do
  [ "$(value "v2_refused[$r]" "$f")" -ge 1 ] || fail "attack: no '$r' refusal counted"
done
[ "$(value stop_requests "$f")" = 0 ] || fail "attack: the forged stop was honoured"
[ "$(value heartbeats "$f")" -ge 2 ] || fail "attack: the genuine heartbeats were not accepted"
# The refusals in the status stream: link_errors (column 32 of the host's CSV) reaches 3 in the
# first quarter of the run's status frames, long before the end-of-run report.
rows=$(($(wc -l < "$dir/attack-status.csv") - 1))
first=$(awk -F, 'NR > 1 && $32 >= 3 { print NR - 1; exit }' "$dir/attack-status.csv")
echo "attack: $rows status frames; link_errors >= 3 from status $first on"
[ -n "$first" ] && [ "$first" -le $((rows / 4)) ] || fail "attack: the refusals did not show in the status frames early"

# (4) The deadman on the authenticated link: one heartbeat, then silence (no heartbeats):
# a protective stop "link lost" 500 ms after the last frame arrived, seen in the status stream
# (controller time: from the first status showing that frame's sequence number to the first
# stopping one with fault bit 9; bound 500 ms - 1 status gap .. + 1 cycle + 2 status gaps).
echo "0 heartbeat" > "$dir/deadman.scn"
run deadman 420 "$dir/deadman.scn" --key "$key_a" --heartbeat-ms 0 --linger-ms 1500
f="$dir/deadman-ctl.txt"
grep -q "^state: protective stop (link lost)" "$f" || fail "deadman: no protective stop 'link lost'"
[ "$(value heartbeats "$f")" -ge 1 ] || fail "deadman: the heartbeat was not accepted"
ms=$(awk -F, 'NR > 1 { if ($35 > last) { last = $35; t_last = $3 }
                        if (t_dead == "" && ($4 == "stopping" || $4 == "stopped") && int($5 / 512) % 2 == 1) t_dead = $3 }
              END { if (t_dead == "" || t_last == "") print -1; else printf "%.1f", (t_dead - t_last) / 1e6 }' \
     "$dir/deadman-status.csv")
echo "deadman: protective stop $ms ms after the last frame (controller time)"
awk -v m="$ms" 'BEGIN { exit !(m >= 480 && m <= 545) }' || fail "deadman: $ms ms, outside [480, 545]"
echo "run-v2-refused: PASS"
