#!/usr/bin/env bash
# The M4F controller image over its emulated LAN9118 against lieact_mxt_sim, inside a network
# namespace this script creates (nothing leaves it): tap0 10.0.0.1/24 in the namespace, QEMU's
# -nic tap on it, the board at 10.0.0.2, the simulator bound to 10.0.0.1:10000.
#   run-mxt-m4f.sh <sim> <qemu-run.sh> <lieact_controller_mxt.elf> <report dir> [cycles
#                  [expect [simulator fault options...]]]
# QEMU's timing follows its (shared, loaded) host, so the image runs with the late-cycle stop
# raised (overrun_stop=): overruns are counted and printed, not acted on.
# Checks: the board answers ping (ARP + ICMP echo through lwIP); every datagram the board sent
# is in the simulator's log; the controller's limit monitor passed; then by <expect>:
# "continue" (default: no lost link, no fault, no refused move, the end command), "lost" (the
# task in fault, the link declared lost), "refused" (drive fault with the controller's error
# code 0x0002xxxx). Exit 77 (CTest skip) with the reason printed when network namespaces
# cannot be created here.
set -uo pipefail
sim=$1 run=$2 image=$3 dir=$4 cycles=${5:-700} expect=${6:-continue}
shift $(( $# < 6 ? $# : 6 ))
fail() { echo "run-mxt-m4f: FAIL: $*"; exit 1; }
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
LIEACT_QEMU_NIC="tap,ifname=tap0,script=no,downscript=no,model=lan9118" LIEACT_QEMU_TIMEOUT=120 \
  in_ns "$run" mps2-an386 "$image" "cycles=$cycles" ip=10.0.0.2 robot=10.0.0.1:10000 overrun_stop=1000000 \
  > "$dir/m4f-controller.txt" 2>&1 &
qemu_pid=$!
sleep 1.0
in_ns ping -c 3 -i 0.2 -W 2 10.0.0.2 > "$dir/ping.txt" 2>&1
ping_rc=$?
wait "$qemu_pid"; crc=$?
for i in $(seq 30); do kill -0 "$sim_pid" 2>/dev/null || break; sleep 0.1; done
kill "$sim_pid" 2>/dev/null; wait "$sim_pid" 2>/dev/null
cat "$dir/ping.txt" "$dir/m4f-controller.txt" "$dir/m4f-sim.txt"
[ $ping_rc -eq 0 ] || fail "the board did not answer ping"
[ $crc -eq 0 ] || fail "the controller image exited $crc"
c="$dir/m4f-controller.txt"
grep -q "controller: limits respected" "$c" || fail "the controller's limit monitor"
grep -q "^datagrams: .* end 1," "$dir/m4f-sim.txt" || fail "no end command"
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
refused)
  [[ "$state" == "state: fault (drive fault)"* ]] || fail "expected a drive fault, $state"
  [ $(( code >> 16 )) = 2 ] || fail "expected a controller error reply code, $code"
  ;;
*) fail "unknown expectation $expect" ;;
esac
sent=$(grep -m1 '^mxt_sent: ' "$c" | awk '{print $2}')
logged=$(( $(wc -l < "$dir/m4f-sim.csv") - 1 ))
[ "$sent" = "$logged" ] || fail "the board sent $sent datagrams, the simulator logged $logged"
echo "run-mxt-m4f: PASS ($expect)"
