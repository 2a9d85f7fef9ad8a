#!/usr/bin/env bash
# The M4F controller image over its emulated LAN9118 against lieact_mxt_sim, inside a network
# namespace this script creates (nothing leaves it): tap0 10.0.0.1/24 in the namespace, QEMU's
# -nic tap on it, the board at 10.0.0.2, the simulator bound to 10.0.0.1:10000.
#   run-mxt-m4f.sh <sim> <qemu-run.sh> <lieact_controller_mxt.elf> <report dir> [cycles
#                  [expect [simulator fault options...]]]
# LIEACT_MXT_M4F_ARGS: more words for the image's command line; the CTests pass
# overrun_stop=1000000 there: QEMU's timing follows its (shared, loaded) host, so the late-cycle
# stop is raised (overruns are counted and printed, not acted on; docs/hil.md).
# Checks: the board answers ping (ARP + ICMP echo through lwIP); every datagram the board sent
# is in the simulator's log; the controller's limit monitor passed; then by <expect>:
# "continue" (default: no lost link, no fault, no refused move, the end command), "lost" (the
# task in fault, the link declared lost), "drops" (continue or lost, whichever the longest run
# of replies the simulator's log shows dropped calls for: 3 or more in a row must be declared
# lost, shorter runs must not), "killed" (the simulator exits mid-motion: the task in fault,
# the link declared lost; its log ends early, so neither the end command nor every datagram
# is in it), "refused" (drive fault with the controller's error code 0x0002xxxx), "stream"
# (the production image lieact_controller_mxt: LIEACT_MXT_STREAM names lieact_stream, which plays tests/hil/data/mxt-m4f-production.scn (moving, jumping and
# reversing targets, rejected input, stop, reset) into the board's UART0 over a unix socket,
# over wire v2 under the key file LIEACT_MXT_KEY (the image gets key= and boot=<key>.boot, the
# boot counter the other M4F image under that key uses: one key, one counter, so no two boots
# share a nonce; without LIEACT_MXT_KEY both sides run the unauthenticated v1, asked for by name):
# the stream completes, the task accepted the commands, rejected the bad input and ends in the
# deadman's protective stop once the stream is over, no lost link; the simulator saw the arm move, refused no move and logged
# no step beyond the per-cycle limit nor a command outside the joint range: its checks stand
# in for the limit monitor the production image does not carry).
# LIEACT_MXT_MODE=xyz: the image sends its moves as XYZ poses (robot=10.0.0.1:10000:xyz); then
# every move the simulator logged must have been one, and the simulator's joints of those poses
# (its own inverse kinematics, in double) must stay inside the joint range, within the per-cycle
# step and, in a run that continues or streams, followed by its encoders within 20 mrad, as the Linux
# controller's XYZ runs (run-mxt.sh).
# The Cortex-M3 production image (mps2-an385, hil_m3_mxt_production) runs through this script
# too, with tests/hil/qemu-run-an385.sh as <qemu-run.sh> (it swaps the machine; the same
# LAN9118 at the same address): the same network, stream and checks.
# LIEACT_MXT_PING_FLOOD: ping options (e.g. "-f -c 2000 -w 8") for a flood of echo requests
# into the board from the namespace, started after the first ping while the session runs (lwIP's
# MXT profile has 3 pool buffers, one REF pbuf, a 1 152 B heap and a 3-frame LAN9118 ring): every
# check of <expect> must hold all the same, and the board must have answered some of the flood
# (its loss and the image's drop counters are printed, not bounded).
# Exit 77 (CTest skip) with the reason printed when network namespaces cannot be created here.
# QEMU keeps the host's time: when the shared host deschedules it, replies miss their deadline
# and the link can be lost without a fault injected. A failed run in which the simulator saw a
# datagram more than 3 periods off its period, or the board started a cycle more than a whole
# period late (jitter max; the image's cycle takes 0.3-1 ms, so only a stopped emulator does
# that), says so and is run again, at most 3 times in all.
set -uo pipefail
if [ -z "${LIEACT_MXT_M4F_ATTEMPT:-}" ]; then
  for attempt in 1 2 3; do
    out=$(LIEACT_MXT_M4F_ATTEMPT=$attempt "$0" "$@" 2>&1); rc=$?
    echo "$out"
    [ $rc -ne 0 ] && echo "$out" | grep -q "run-mxt-m4f: host stall" && [ $attempt -lt 3 ] && { echo "run-mxt-m4f: attempt $attempt inconclusive, again"; continue; }
    exit $rc
  done
fi
sim=$1 run=$2 image=$3 dir=$4 cycles=${5:-700} expect=${6:-continue}
shift $(( $# < 6 ? $# : 6 ))
fail() {
  echo "run-mxt-m4f: FAIL: $*"
  gap=$(awk '/^period_abs_error_us:/ { print int($NF) }' "$dir/m4f-sim.txt" 2>/dev/null)
  late=$(awk '/^jitter_ns: / { print $(NF-2) } /^jitter_ns_max: / { print $2 }' "$dir/m4f-controller.txt" 2>/dev/null | head -n1)
  if [ -n "$gap" ] && [ "$gap" -gt 21330 ]; then echo "run-mxt-m4f: host stall: the simulator saw a datagram ${gap} us off its period"
  elif [ -n "$late" ] && [ "$late" -gt 7110000 ]; then echo "run-mxt-m4f: host stall: the board started a cycle ${late} ns late"; fi
  exit 1
}
mode_suffix=""
[ "${LIEACT_MXT_MODE:-joint}" = xyz ] && mode_suffix=":xyz"
mkdir -p "$dir"
ns=lieact-mxt-$$
if ! ip netns add "$ns" 2> "$dir/netns.err"; then
  echo "run-mxt-m4f: SKIP: cannot create a network namespace: $(cat "$dir/netns.err")"
  exit 77
fi
cleanup() { ip netns pids "$ns" 2>/dev/null | xargs -r kill 2>/dev/null; ip netns del "$ns" 2>/dev/null; }
trap cleanup EXIT
in_ns() { ip netns exec "$ns" "$@"; }
in_ns ip link set lo up
in_ns ip tuntap add dev tap0 mode tap || fail "no tap device in the namespace"
in_ns ip addr add 10.0.0.1/24 dev tap0
in_ns ip link set tap0 up
in_ns "$sim" --bind 10.0.0.1 --port 10000 --allow-non-loopback --log "$dir/m4f-sim.csv" --seed 20261223 "$@" > "$dir/m4f-sim.txt" 2>&1 &
sim_pid=$!
sleep 0.2
kill -0 "$sim_pid" 2>/dev/null || { cat "$dir/m4f-sim.txt"; fail "the simulator did not start"; }
uart=()
link_args=()
if [ "$expect" = stream ]; then
  rm -f "$dir/uart.sock"
  if [ -n "${LIEACT_MXT_KEY:-}" ]; then
    link=(--key "$LIEACT_MXT_KEY"); link_args=("key=$LIEACT_MXT_KEY" "boot=$LIEACT_MXT_KEY.boot")
  else
    link=(--insecure-v1); link_args=(insecure-v1)
  fi
  "${LIEACT_MXT_STREAM:?LIEACT_MXT_STREAM: the lieact_stream binary}" --link "unix-listen:$dir/uart.sock" "${link[@]}" \
    --scenario "$(dirname "$0")/data/mxt-m4f-production.scn" --sync 4 > "$dir/m4f-stream.txt" 2>&1 &
  stream_pid=$!
  for i in $(seq 50); do [ -S "$dir/uart.sock" ] && break; sleep 0.05; done
  uart=(LIEACT_QEMU_UART="unix:$dir/uart.sock")
fi
env "${uart[@]}" LIEACT_QEMU_NIC="tap,ifname=tap0,script=no,downscript=no,model=lan9118" LIEACT_QEMU_TIMEOUT=120 \
  ip netns exec "$ns" "$run" mps2-an386 "$image" "cycles=$cycles" ip=10.0.0.2 robot=10.0.0.1:10000$mode_suffix ${LIEACT_MXT_M4F_ARGS:-} "${link_args[@]}" \
  > "$dir/m4f-controller.txt" 2>&1 &
qemu_pid=$!
sleep 1.0
in_ns ping -c 3 -i 0.2 -W 2 10.0.0.2 > "$dir/ping.txt" 2>&1
ping_rc=$?
flood_pid=""
if [ -n "${LIEACT_MXT_PING_FLOOD:-}" ]; then
  # shellcheck disable=SC2086  # the options are words
  in_ns ping -q ${LIEACT_MXT_PING_FLOOD} 10.0.0.2 > "$dir/ping-flood.txt" 2>&1 &
  flood_pid=$!
fi
wait "$qemu_pid"; crc=$?
flood_rc=0
if [ -n "$flood_pid" ]; then wait "$flood_pid"; flood_rc=$?; fi
for i in $(seq 30); do kill -0 "$sim_pid" 2>/dev/null || break; sleep 0.1; done
kill "$sim_pid" 2>/dev/null; wait "$sim_pid" 2>/dev/null
stream_rc=0
if [ "$expect" = stream ]; then wait "$stream_pid"; stream_rc=$?; cat "$dir/m4f-stream.txt"; fi
cat "$dir/ping.txt" "$dir/m4f-controller.txt" "$dir/m4f-sim.txt"
[ $ping_rc -eq 0 ] || fail "the board did not answer ping"
if [ -n "$flood_pid" ]; then
  cat "$dir/ping-flood.txt"
  flood_rx=$(sed -n 's/.* \([0-9][0-9]*\) received.*/\1/p' "$dir/ping-flood.txt" | head -n1)
  flood_tx=$(sed -n 's/^\([0-9][0-9]*\) packets transmitted.*/\1/p' "$dir/ping-flood.txt" | head -n1)
  echo "run-mxt-m4f: ping flood: ${flood_tx:-?} sent, ${flood_rx:-?} answered (ping exit $flood_rc);" \
    "$(grep -E '^(net_in_no_pbuf|lan9118_rx_dropped|lan9118_rx_oversize|mxt_misses): ' "$dir/m4f-controller.txt" | tr '\n' ' ')"
  [ -n "$flood_rx" ] && [ "$flood_rx" -gt 0 ] || fail "the board answered none of the ping flood"
fi
[ $crc -eq 0 ] || fail "the controller image exited $crc"
c="$dir/m4f-controller.txt"
if [ "$expect" != stream ]; then grep -q "controller: limits respected" "$c" || fail "the controller's limit monitor"; fi
if [ "$expect" = drops ]; then
  run=$(awk -F, 'NR > 1 { if ($6 == "dropped") { r++; if (r > m) m = r } else r = 0 } END { print m + 0 }' "$dir/m4f-sim.csv")
  echo "run-mxt-m4f: longest run of dropped replies: $run"
  if [ "$run" -ge 3 ]; then expect=lost; else expect=continue; fi
fi
if [ "$expect" != killed ]; then grep -q "^datagrams: .* end 1," "$dir/m4f-sim.txt" || fail "no end command"; fi
lost=$(grep -m1 '^mxt_lost_events: ' "$c" | awk '{print $2}')
code=$(grep -m1 '^mxt_fault_code: ' "$c" | awk '{print $2}')
state=$(grep -m1 '^state: ' "$c")
case "$expect" in
continue)
  [[ "$state" == "state: following"* || "$state" == "state: holding"* ]] || fail "expected to continue, $state"
  [ "$lost" = 0 ] || fail "the link was declared lost"
  [ "$code" = 0 ] || fail "a fault: code $code"
  grep -q "^refused: 0 " "$dir/m4f-sim.txt" || fail "the simulator refused a move"
  ;;
lost)
  [[ "$state" == "state: fault (lost feedback)"* ]] || fail "expected a lost-feedback fault, $state"
  [ "$lost" -ge 1 ] || fail "the link was never declared lost"
  grep -q "^refused: 0 " "$dir/m4f-sim.txt" || fail "the simulator refused a move"
  ;;
killed)
  [[ "$state" == "state: fault (lost feedback)"* ]] || fail "expected a lost-feedback fault, $state"
  [ "$lost" -ge 1 ] || fail "the link was never declared lost"
  ;;
stream)
  [ $stream_rc -eq 0 ] || fail "lieact_stream exited $stream_rc"
  if [ -n "${LIEACT_MXT_KEY:-}" ]; then
    grep -q "^controller: wire v2, key id " "$c" || fail "the image did not run wire v2"
    [ "$(grep -m1 '^v2_sessions: ' "$c" | awk '{print $2}')" -ge 1 ] || fail "no wire v2 session"
  fi
  state=$(grep -m1 '^controller: state ' "$c")
  # The defined end: the command-link deadman's stop (500 ms after the stream's last frame at
  # 6.5 s, which with the v2 handshake and the clock sync ends about 7.4 s after the board starts;
  # the run lasts 1400 cycles, about 10 s of controller time).
  [[ "$state" == "controller: state protective stop (link lost)" ]] || fail "expected the deadman's stop after the stream, $state"
  num() { grep -m1 "^$1: " "$2" | awk '{print $2}'; }
  [ "$(num commands_accepted "$c")" -ge 6 ] || fail "expected the 6 relative targets and the reset accepted"
  [ "$(num stop_requests "$c")" -ge 1 ] && [ "$(num reset_requests "$c")" -ge 1 ] || fail "stop or reset not seen"
  [ "$(num rejected_task "$c")" -ge 1 ] || fail "the feature outside the workspace was not rejected"
  awk '/^max_step_ratio:/ { if ($2 <= 0.05 || $2 > 1.0) exit 1 }' "$dir/m4f-sim.txt" || fail "the arm did not move, or stepped beyond the per-cycle limit"
  awk '/^min_margin_rad:/ { if ($2 <= 0) exit 1 }' "$dir/m4f-sim.txt" || fail "a command outside the joint range"
  awk '/^max_follow_rad:/ { if ($2 > 0.02) exit 1 }' "$dir/m4f-sim.txt" || fail "encoders lag the commands by more than 0.02 rad"
  [ "$lost" = 0 ] || fail "the link was declared lost"
  [ "$code" = 0 ] || fail "a fault: code $code"
  grep -q "^refused: 0 " "$dir/m4f-sim.txt" || fail "the simulator refused a move"
  ;;
refused)
  [[ "$state" == "state: fault (drive fault)"* ]] || fail "expected a drive fault, $state"
  [ $(( code >> 16 )) = 2 ] || fail "expected a controller error reply code, $code"
  ;;
*) fail "unknown expectation $expect" ;;
esac
if [ -n "$mode_suffix" ]; then
  s="$dir/m4f-sim.txt"
  moves=$(grep -m1 "^datagrams: " "$s" | sed -n 's/.* move \([0-9]*\).*/\1/p')
  xyz=$(grep -m1 '^xyz_moves: ' "$s" | awk '{print $2}')
  [ -n "$xyz" ] && [ "$xyz" -gt 0 ] || fail "no XYZ move reached the simulator"
  [ "$moves" = "$xyz" ] || fail "XYZ mode, but $xyz of $moves moves were XYZ"
  awk '/^min_margin_rad:/ { if ($2 <= 0) exit 1 }' "$s" || fail "an XYZ move whose joints are outside the joint range"
  awk '/^max_step_ratio:/ { if ($2 <= 0.01 || $2 > 1.0) exit 1 }' "$s" || fail "the arm did not move, or stepped beyond the per-cycle limit: $(grep max_step "$s")"
  if [ "$expect" = continue ] || [ "$expect" = stream ]; then
    awk '/^max_follow_rad:/ { if ($2 > 0.02) exit 1 }' "$s" || fail "encoders lag the commands by more than 0.02 rad"
  fi
  echo "run-mxt-m4f: XYZ moves: $xyz of $moves"
fi
sent=$(grep -m1 '^mxt_sent: ' "$c" | awk '{print $2}')
logged=$(( $(wc -l < "$dir/m4f-sim.csv") - 1 ))
if [ "$expect" != killed ]; then
  [ "$sent" = "$logged" ] || fail "the board sent $sent datagrams, the simulator logged $logged"
fi
echo "run-mxt-m4f: PASS ($expect)"
