#!/usr/bin/env bash
# DDS transport benchmark (docs/transport.md "Benchmarks"), loopback-only domain, separate
# processes, in one script so the figures come from the same machine state:
#   ddsperf ping/pong, continuous, at 500 Hz and at 500 Hz secured. ddsperf's ping already
#   reports half the round trip (its process_pong records (now - source timestamp) / 2; lieact's
#   own ping/pong below measures the full round trip and lands at 2 x ddsperf's figure), so
#   ddsperf's median is the one-way reference as printed;
#   lieact one-way feature latency publisher (500 Hz) -> the Linux controller's inbox
#   (lieact_controller --dds stamps each feature as it is pushed into the control task's
#   inbox), p50 / p99 / max, plain and with DDS Security (goal: median <= 1.5 x ddsperf's half
#   round trip; reported, not asserted: the machine is shared); every feature must reach the
#   inbox (asserted);
#   lieact's own ping/pong round trip at the same rate (its half = the same measure as
#   ddsperf's, with lieact's type and QoS) and the one-way time of each of its two hops;
#   the long run only: the one-way latency to a bare DDS reader (lieact_dds_bench sub, delivery
#   in Cyclone's receive thread), to a waitset reader in its own thread (the delivery lieact
#   used before), with a publisher that never lets its CPU idle (--spin), and secured;
#   sustained 10 000 features/s on the reliable activation topic (zero loss asserted) and on
#   the best-effort one (loss counted); CPU per feature on both sides.
# usage: run-dds-bench.sh <lieact_dds_bench> <make-security.sh> <workdir> <domain> <lieact_controller> [--short]
set -euo pipefail
bench=$1 make=$2 work=$3 domain=$4 controller=$5
short=${6:-}
mkdir -p "$work"
cd "$work"
# Latency runs at 500 features/s: the control task drains at most 8 inbox items per 7.11 ms
# cycle into an inbox of 16, so 1 kHz (7 a cycle) overflows it whenever a cycle is late on
# this shared machine; ddsperf's reference runs at the same rate.
lat_n=3000 rate_s=2 dur=3 hz=500
if [ "$short" = "--short" ]; then lat_n=600 rate_s=1 dur=2; fi
# ddsperf reads its configuration from CYCLONEDDS_URI: the XML of the domain the lieact tools
# configure themselves (transport::domain_xml, printed by lieact_dds_bench xml), loopback only;
# secured with the identity "perf" (make-security.sh: ddsperf's topics only, the same
# governance, payloads encrypted as on lieact's topics).
"$make" security "$domain" "$domain" > /dev/null
# median of the numbers on stdin (one a line)
median() { sort -g | awk '{v[NR] = $1} END {if (NR == 0) print "nan"; else print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2}'; }
# perf <label> <ping args...>: ddsperf ping/pong; sets half50 / half99 (us, half the round
# trip as ddsperf prints it): the medians of its per-second p50 and p99 (one starved second on
# this shared machine does not decide).
perf() {
  local label=$1
  shift
  timeout 30 ddsperf -i "$domain" -D $((dur + 1)) pong > "ddsperf-pong-$label.txt" 2>&1 &
  local pong=$!
  timeout 30 ddsperf -i "$domain" -D "$dur" ping "$@" > "ddsperf-ping-$label.txt" 2>&1 || true
  wait $pong || true
  half50=$(sed -nE 's/.* 50% ([0-9.]+)us.*/\1/p' "ddsperf-ping-$label.txt" | median)
  half99=$(sed -nE 's/.* 99% ([0-9.]+)us.*/\1/p' "ddsperf-ping-$label.txt" | median)
  echo "ddsperf half round trip ($label) us: p50 $half50 p99 $half99"
}
CYCLONEDDS_URI=$("$bench" xml)
export CYCLONEDDS_URI
perf continuous waitset
half_c=$half50
# At the rate of lieact's runs: every sample wakes idle threads, as in lieact's runs.
perf "$hz Hz" ${hz}Hz waitset
half_k=$half50
unset CYCLONEDDS_URI
# lieact's own ping/pong, the same pattern as ddsperf's (ping waits on a waitset; pong echoes
# from its listener): the round trip of lieact's type and QoS, and its two hops one way each.
"$bench" pong --domain "$domain" --count "$lat_n" > pong-lieact.txt 2>&1 &
pongp=$!
sleep 0.3
"$bench" ping --domain "$domain" --count "$lat_n" --rate "$hz" > ping-lieact.txt 2>&1 || true
wait $pongp || true
echo "lieact $(grep -h 'bench ping' ping-lieact.txt || echo 'bench ping: no result')"
CYCLONEDDS_URI=$("$bench" xml --secure "$PWD/security" perf)
export CYCLONEDDS_URI
perf "$hz Hz, secured" ${hz}Hz waitset
half_ks=$half50
unset CYCLONEDDS_URI

pair() {  # pair <label> <sub args...> -- <pub args...>
  local label=$1
  shift
  local sub=() pub=()
  while [ "$1" != "--" ]; do sub+=("$1"); shift; done
  shift
  pub=("$@")
  "$bench" sub --domain "$domain" "${sub[@]}" > "sub-$label.txt" 2>&1 &
  local s=$!
  sleep 0.3
  "$bench" pub --domain "$domain" "${pub[@]}" > "pub-$label.txt" 2>&1 || true
  local rc=0
  wait $s || rc=$?
  echo "== $label"
  grep -h "bench" "pub-$label.txt" "sub-$label.txt" | grep -v ready
  return $rc
}
# ctl <label> <cycles> <controller args...> -- <pub args...>: the publisher against
# lieact_controller --dds; prints the controller's DDS input counts and inbox latency.
ctl() {
  local label=$1 cycles=$2
  shift 2
  local cargs=() pub=()
  while [ "$1" != "--" ]; do cargs+=("$1"); shift; done
  shift
  pub=("$@")
  "$controller" --dds "$domain" "${cargs[@]}" cycles="$cycles" > "ctl-$label.txt" 2>&1 &
  local c=$!
  sleep 0.3
  "$bench" pub --domain "$domain" "${pub[@]}" > "pub-$label.txt" 2>&1 || true
  wait $c || true
  echo "== $label"
  grep -h "bench" "pub-$label.txt"
  grep -h "dds input" "ctl-$label.txt"
}
# all_in <label> <n>: every one of the n features reached the controller's DDS input and is
# accounted for: pushed into the inbox or refused because it was full (the task's own drop,
# counted; it depends on how late the cycles run on the machine), none invalid.
all_in() {
  local f full
  f=$(sed -nE 's/.*dds input: .*features ([0-9]+), commands [0-9]+, invalid 0, inbox full ([0-9]+),.*/\1 \2/p' "ctl-$1.txt")
  [ -n "$f" ] || return 1
  read -r f full <<< "$f"
  [ $((f + full)) -eq "$2" ]
}
fail=0
# Controller cycles (7.11 ms): DDS start, clock exchange and matching (the secured one with
# its handshakes), the features, the publisher's linger.
cyc=$(( (lat_n * 1000 / hz + 3000) * 1000 / 7110 ))
cyc_s=$(( (lat_n * 1000 / hz + 4000) * 1000 / 7110 ))
ctl inbox $cyc -- --count $lat_n --rate $hz
all_in inbox $lat_n || { echo "controller inbox: features missing"; fail=1; }
ctl inbox-secure $cyc_s --secure security bridge -- --count $lat_n --rate $hz --secure security association
all_in inbox-secure $lat_n || { echo "controller inbox (secured): features missing"; fail=1; }
if [ "$short" != "--short" ]; then
  pair latency --count $lat_n -- --count $lat_n --rate $hz || fail=1
  pair latency-waitset --count $lat_n --waitset -- --count $lat_n --rate $hz || fail=1
  pair latency-spin --count $lat_n -- --count $lat_n --rate $hz --spin || fail=1
  pair latency-secure --count $lat_n --secure security bridge -- --count $lat_n --rate $hz --secure security association || fail=1
fi
if [ "$short" != "--short" ]; then
  # Interleaved rounds (the load of this shared machine drifts within a minute): ddsperf at
  # the rate, then the controller inbox, three times; the ratio of each round.
  for k in 1 2 3; do
    CYCLONEDDS_URI=$("$bench" xml) perf "$hz Hz, round $k" ${hz}Hz waitset > /dev/null
    ctl "inbox-round-$k" $(( (1000 * 1000 / hz + 3000) * 1000 / 7110 )) -- --count 1000 --rate $hz > /dev/null
    r=$(sed -nE 's/.*inbox latency us n [0-9]+ p50 ([0-9.]+) .*/\1/p' "ctl-inbox-round-$k.txt")
    awk -v k="$k" -v d="$half50" -v r="$r" 'BEGIN{printf "round %d: ddsperf half round trip %.1f us, inbox median %.1f us, ratio %.2f\n", k, d, r, r / d}'
  done
fi
n=$((10000 * rate_s))
pair rate-reliable --count $n -- --count $n --rate 10000 || fail=1
pair rate-best-effort --count $n --best-effort -- --count $n --rate 10000 --best-effort || true
p50=$(sed -nE 's/.*inbox latency us n [0-9]+ p50 ([0-9.]+) .*/\1/p' ctl-inbox.txt)
p50s=$(sed -nE 's/.*inbox latency us n [0-9]+ p50 ([0-9.]+) .*/\1/p' ctl-inbox-secure.txt)
goal() {  # goal <ours label> <our median> <reference label> <ddsperf half round trip median>
  awk -v o="$1" -v a="$2" -v n="$3" -v r="$4" 'BEGIN{g=(a <= 1.5 * r) ? "met" : "NOT met"; printf "goal inbox median (%s) <= 1.5 x ddsperf half round trip (%s): %.1f us vs %.1f us: %s\n", o, n, a, 1.5 * r, g}'
}
goal plain "$p50" "$hz Hz" "$half_k"
goal secured "$p50s" "$hz Hz, secured" "$half_ks"
goal plain "$p50" continuous "$half_c"
if [ $fail -ne 0 ]; then echo "dds bench: FAIL (loss on a reliable topic or a tool error)"; exit 1; fi
echo "dds bench: PASS"
