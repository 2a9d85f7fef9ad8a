#!/usr/bin/env bash
# MXT runs of the Linux controller against lieact_mxt_sim over loopback (docs/hil.md).
#   run-mxt.sh hil   <sim> <lieact_hil> <controller> <report dir>
#       the HIL scenario (lieact_hil) with the arm behind the simulator; then the simulator's
#       own log must show no refused move, steps within the per-cycle limit, commands inside
#       the joint range and the encoders following the commands.
#   run-mxt.sh fault <sim> <controller> <report dir> <name> <cycles> <expect> [sim fault options...]
#       the self-fed controller (--link none) for <cycles> cycles against the simulator with the
#       fault; <expect> is the defined end: "continue" (following, no fault, no lost link),
#       "lost" (fault state, the link declared lost within the stated cycles), "refused"
#       (fault: controller error reply), "killed" (the simulator gone: lost feedback), "drops"
#       (continue or lost, whichever the simulator's log of dropped replies calls for).
# LIEACT_MXT_MODE=xyz: the controller sends its moves as XYZ poses (--robot mxt:<ip>:<port>:xyz)
# and every move the simulator logs must have been one.
# Ports: one per run, from the process id, retried when taken. Nothing leaves 127.0.0.1.
set -uo pipefail
mode=$1; shift
fail() { echo "run-mxt: FAIL: $*"; exit 1; }
val() { grep -m1 "^$2: " "$1" | sed "s/^$2: //" | awk '{print $1}'; }
mode_suffix=""
[ "${LIEACT_MXT_MODE:-joint}" = xyz ] && mode_suffix=":xyz"
check_mode() {  # XYZ runs: the simulator saw XYZ moves only
  [ -z "$mode_suffix" ] && return 0
  local moves xyz
  moves=$(grep -m1 "^datagrams: " "$1" | sed -n 's/.* move \([0-9]*\).*/\1/p')
  xyz=$(val "$1" xyz_moves)
  [ -n "$xyz" ] && [ "$xyz" -gt 0 ] || fail "no XYZ move reached the simulator"
  [ -z "$moves" ] || [ "$moves" = "$xyz" ] || fail "XYZ mode, but $xyz of $moves moves were XYZ"
}

start_sim() {  # start_sim <log> <out> [args...]: sets sim_pid and port
  local log=$1 out=$2; shift 2
  for attempt in 1 2 3 4 5; do
    port=$(( 20000 + ($$ * 7 + attempt * 131 + RANDOM) % 30000 ))
    "$sim" --port "$port" --log "$log" "$@" > "$out" 2>&1 &
    sim_pid=$!
    sleep 0.2
    if kill -0 "$sim_pid" 2>/dev/null; then return 0; fi
  done
  cat "$out"; fail "the simulator did not start"
}

check_sim_log() {  # the simulator's summary: no refusal, limits kept
  local out=$1
  grep -q "^refused: 0 " "$out" || fail "the simulator refused a move: $(grep '^refused' "$out")"
  awk '/^max_step_ratio:/ { if ($2 > 1.0) exit 1 }' "$out" || fail "a step beyond the per-cycle limit: $(grep max_step "$out")"
  awk '/^min_margin_rad:/ { if ($2 <= 0) exit 1 }' "$out" || fail "a command outside the joint range"
}

case "$mode" in
hil)
  sim=$1 hil=$2 ctl=$3 dir=$4
  mkdir -p "$dir"
  start_sim "$dir/mxt-sim.csv" "$dir/mxt-sim.txt"
  # The scenario checks the command path and the tracking through the MXT backend, not the
  # link budget: the simulator is a process on a shared host that can be descheduled for
  # tens of milliseconds, which a real robot controller never is. So the link is declared
  # lost after 30 unanswered cycles (213 ms) and the task's watchdog waits as long; the
  # production budget (3 misses, an 8-cycle watchdog) is what the fault runs below check.
  # LIEACT_HIL_LINK: "--key <file>" (wire v2, CTest) or "--insecure-v1" (the default).
  # shellcheck disable=SC2086
  "$hil" --board linux --controller "$ctl" ${LIEACT_HIL_LINK:---insecure-v1} --controller-arg --robot --controller-arg "mxt:127.0.0.1:$port$mode_suffix" \
    --controller-arg mxt_lost_after=30 --controller-arg watchdog_cycles=30 --report "$dir"
  rc=$?
  for i in $(seq 50); do kill -0 "$sim_pid" 2>/dev/null || break; sleep 0.1; done
  kill "$sim_pid" 2>/dev/null; wait "$sim_pid" 2>/dev/null
  cat "$dir/mxt-sim.txt"
  [ $rc -eq 0 ] || fail "lieact_hil exit $rc"
  check_sim_log "$dir/mxt-sim.txt"
  check_mode "$dir/mxt-sim.txt"
  # The encoders follow the commands within 20 mrad (one cycle at the joint speeds used).
  awk '/^max_follow_rad:/ { if ($2 > 0.02) exit 1 }' "$dir/mxt-sim.txt" || fail "encoders lag the commands by more than 0.02 rad"
  grep -q "^datagrams: .* end 1," "$dir/mxt-sim.txt" || fail "no end command at the controller's exit"
  echo "run-mxt: PASS hil"
  ;;
fault)
  sim=$1 ctl=$2 dir=$3 name=$4 cycles=$5 expect=$6; shift 6
  mkdir -p "$dir"
  # A run that must continue fails on a host stall too: the simulator (or the controller)
  # descheduled for more than the link budget (3 cycles) looks like 3 lost replies. Such a
  # run is repeated, at most 3 times, when the simulator's log shows the stall: a datagram
  # received more than 3 periods (21.33 ms) after the one before. Runs that must end in a
  # fault are never repeated (a stall cannot undo a fault).
  if [ -z "${RUN_MXT_ATTEMPT:-}" ]; then
    for attempt in 1 2 3; do
      out=$(RUN_MXT_ATTEMPT=$attempt "$0" fault "$sim" "$ctl" "$dir" "$name" "$cycles" "$expect" "$@")
      rc=$?
      echo "$out"
      [ $rc -eq 0 ] && exit 0
      case "$expect" in continue|drops) ;; *) exit 1 ;; esac
      gap=$(awk -F, 'NR > 2 && $9 + 0 > m { m = $9 + 0 } END { printf "%d", m }' "$dir/$name-sim.csv")
      if [ "$gap" -gt 21330 ] && [ $attempt -lt 3 ]; then
        echo "run-mxt: host stall: the simulator received a datagram ${gap} us after the one before; attempt $attempt inconclusive, again"
        continue
      fi
      exit 1
    done
  fi
  start_sim "$dir/$name-sim.csv" "$dir/$name-sim.txt" --seed 20261223 "$@"
  timeout 60 "$ctl" --link none --robot "mxt:127.0.0.1:$port$mode_suffix" "cycles=$cycles" > "$dir/$name-controller.txt" 2>&1
  crc=$?
  for i in $(seq 30); do kill -0 "$sim_pid" 2>/dev/null || break; sleep 0.1; done
  kill "$sim_pid" 2>/dev/null; wait "$sim_pid" 2>/dev/null
  c="$dir/$name-controller.txt"
  cat "$c" "$dir/$name-sim.txt" | grep -E "^(state|mxt_|lieact_mxt_sim|datagrams|replies|refused|tcount|xyz_moves|max_|min_|period|controller: (LIMITS|limits))"
  state=$(grep -m1 '^state: ' "$c")
  lost=$(val "$c" mxt_lost_events); code=$(val "$c" mxt_fault_code)
  grep -q "controller: limits respected" "$c" || fail "$name: the controller's limit monitor"
  [ -n "$lost" ] || fail "$name: no MXT report from the controller (exit $crc)"
  if [ "$expect" = drops ]; then
    # Random drops: the defined end follows from the simulator's log. A run of
    # mxt_lost_after (3) or more unanswered datagrams in a row must be declared lost; shorter
    # runs must not.
    run=$(awk -F, 'NR > 1 { if ($6 == "dropped") { r++; if (r > m) m = r } else r = 0 } END { print m + 0 }' "$dir/$name-sim.csv")
    echo "run-mxt: longest run of dropped replies: $run"
    if [ "$run" -ge 3 ]; then expect=lost; else expect=continue; fi
  fi
  # Nothing lost from the logs: every datagram the controller sent is a line of the
  # simulator's log (not when the simulator was killed before the end).
  sent=$(val "$c" mxt_sent); logged=$(( $(wc -l < "$dir/$name-sim.csv") - 1 ))
  if [ "$expect" != killed ]; then
    [ "$sent" = "$logged" ] || fail "$name: the controller sent $sent datagrams, the simulator logged $logged"
  fi
  case "$expect" in
  continue)
    [[ "$state" == "state: following"* || "$state" == "state: holding"* ]] || fail "$name: expected to continue, $state"
    [ "$lost" = 0 ] || fail "$name: link declared lost $lost times"
    [ "$code" = 0x00000000 ] || fail "$name: fault code $code"
    check_sim_log "$dir/$name-sim.txt"
    ;;
  lost)
    [[ "$state" == "state: fault"* ]] || fail "$name: expected a fault, $state"
    [ "$lost" -ge 1 ] || fail "$name: the link was never declared lost"
    check_sim_log "$dir/$name-sim.txt"
    ;;
  refused)
    [[ "$state" == "state: fault (drive fault)"* ]] || fail "$name: expected a drive fault, $state"
    [[ "$code" == 0x0002* ]] || fail "$name: expected a controller error reply fault code, $code"
    ;;
  killed)
    [[ "$state" == "state: fault"* ]] || fail "$name: expected a fault, $state"
    [ "$lost" -ge 1 ] || fail "$name: the link was never declared lost"
    ;;
  *) fail "unknown expectation $expect" ;;
  esac
  check_mode "$dir/$name-sim.txt"
  echo "run-mxt: PASS $name ($expect)"
  ;;
*) fail "mode is hil or fault" ;;
esac
