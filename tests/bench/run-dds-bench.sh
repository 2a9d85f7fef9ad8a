#!/usr/bin/env bash
# DDS transport benchmark (docs/transport.md "Benchmarks"), loopback-only domain, separate
# processes, in one script so the figures come from the same machine state:
#   ddsperf ping/pong round trip, continuous and at 1 kHz (its median / 2 = the reference
#   one-way time);
#   lieact one-way feature latency publisher (1 kHz) -> the Linux controller's inbox
#   (lieact_controller --dds stamps each feature as it is pushed into the control task's
#   inbox), p50 / p99 / max, plain and with DDS Security (goal: median <= 1.5 x ddsperf's half
#   round trip; reported, not asserted: the machine is shared); every feature must reach the
#   inbox (asserted);
#   the same to a bare DDS reader (lieact_dds_bench sub: delivery in Cyclone's receive thread;
#   the long run adds a waitset reader in its own thread, the delivery lieact used before);
#   sustained 10 000 features/s on the reliable activation topic (zero loss asserted) and on
#   the best-effort one (loss counted); CPU per feature on both sides.
# usage: run-dds-bench.sh <lieact_dds_bench> <make-security.sh> <workdir> <domain> <lieact_controller> [--short]
set -euo pipefail
bench=$1 make=$2 work=$3 domain=$4 controller=$5
short=${6:-}
mkdir -p "$work"
cd "$work"
lat_n=3000 rate_s=2 dur=3
if [ "$short" = "--short" ]; then lat_n=1000 rate_s=1 dur=2; fi
# ddsperf reads its configuration from CYCLONEDDS_URI: the same loopback-only domain the lieact
# tools configure themselves (transport::domain_xml).
export CYCLONEDDS_URI='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>30</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
timeout 30 ddsperf -i "$domain" -D $((dur + 1)) pong > ddsperf-pong.txt 2>&1 &
pong=$!
timeout 30 ddsperf -i "$domain" -D "$dur" ping waitset > ddsperf-ping.txt 2>&1 || true
wait $pong || true
line=$(grep " 50% " ddsperf-ping.txt | tail -1 || true)
rtt50=$(sed -E 's/.* 50% ([0-9.]+)us.*/\1/' <<< "$line")
rtt99=$(sed -E 's/.* 99% ([0-9.]+)us.*/\1/' <<< "$line")
echo "ddsperf round trip us: p50 $rtt50 p99 $rtt99 (half: $(awk "BEGIN{print $rtt50/2}"))"
# The same at lieact's 1 kHz (idle threads wake for every sample, as in lieact's run).
timeout 30 ddsperf -i "$domain" -D $((dur + 1)) pong > ddsperf-pong-1k.txt 2>&1 &
pong=$!
timeout 30 ddsperf -i "$domain" -D "$dur" ping 1000Hz waitset > ddsperf-ping-1k.txt 2>&1 || true
wait $pong || true
line=$(grep " 50% " ddsperf-ping-1k.txt | tail -1 || true)
rtt50k=$(sed -E 's/.* 50% ([0-9.]+)us.*/\1/' <<< "$line")
rtt99k=$(sed -E 's/.* 99% ([0-9.]+)us.*/\1/' <<< "$line")
echo "ddsperf round trip at 1 kHz us: p50 $rtt50k p99 $rtt99k (half: $(awk "BEGIN{print $rtt50k/2}"))"
"$make" security "$domain" "$domain" > /dev/null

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
# checks that the controller's inbox got all n features: "features <n>, ... inbox full 0"
all_in() { grep -q "features $2, commands [0-9]*, invalid 0, inbox full 0" "ctl-$1.txt"; }
fail=0
# Controller cycles (7.11 ms): DDS start, clock exchange and matching (the secured one with
# its handshakes), the features at 1 kHz, the publisher's linger.
cyc=$(( (lat_n + 4000) * 1000 / 7110 ))
cyc_s=$(( (lat_n + 5000) * 1000 / 7110 ))
ctl inbox $cyc -- --count $lat_n --rate 1000
all_in inbox $lat_n || { echo "controller inbox: features missing"; fail=1; }
ctl inbox-secure $cyc_s --secure security bridge -- --count $lat_n --rate 1000 --secure security association
all_in inbox-secure $lat_n || { echo "controller inbox (secured): features missing"; fail=1; }
pair latency --count $lat_n -- --count $lat_n --rate 1000 || fail=1
if [ "$short" != "--short" ]; then
  pair latency-waitset --count $lat_n --waitset -- --count $lat_n --rate 1000 || fail=1
  pair latency-spin --count $lat_n -- --count $lat_n --rate 1000 --spin || fail=1
fi
pair latency-secure --count $lat_n --secure security bridge -- --count $lat_n --rate 1000 --secure security association || fail=1
n=$((10000 * rate_s))
pair rate-reliable --count $n -- --count $n --rate 10000 || fail=1
pair rate-best-effort --count $n --best-effort -- --count $n --rate 10000 --best-effort || true
p50=$(sed -nE 's/.*inbox latency us n [0-9]+ p50 ([0-9.]+) .*/\1/p' ctl-inbox.txt)
p50s=$(sed -nE 's/.*inbox latency us n [0-9]+ p50 ([0-9.]+) .*/\1/p' ctl-inbox-secure.txt)
for ref in "continuous:$rtt50" "1 kHz:$rtt50k"; do
  for ours in "plain:$p50" "secured:$p50s"; do
    awk -v a="${ours#*:}" -v o="${ours%%:*}" -v r="${ref#*:}" -v n="${ref%%:*}" 'BEGIN{g=(a <= 1.5 * r / 2) ? "met" : "NOT met"; printf "goal inbox median (%s) <= 1.5 x ddsperf half round trip (%s): %.1f us vs %.1f us: %s\n", o, n, a, 1.5 * r / 2, g}'
  done
done
if [ $fail -ne 0 ]; then echo "dds bench: FAIL (loss on a reliable topic or a tool error)"; exit 1; fi
echo "dds bench: PASS"
