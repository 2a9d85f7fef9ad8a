#!/usr/bin/env bash
# DDS transport benchmark (docs/transport.md "Benchmarks"), loopback-only domain, separate
# processes, in one script so the figures come from the same machine state:
#   ddsperf ping/pong round trip (its median / 2 = the reference one-way time);
#   lieact one-way feature latency publisher -> subscriber inbox (the take after the waitset
#   wakes), p50 / p99 / max, plain and with DDS Security (goal: median <= 1.5 x ddsperf's half
#   round trip; reported, not asserted: the machine is shared);
#   sustained 10 000 features/s on the reliable activation topic (zero loss asserted) and on
#   the best-effort one (loss counted); CPU per feature on both sides.
# usage: run-dds-bench.sh <lieact_dds_bench> <make-security.sh> <workdir> <domain> [--short]
set -euo pipefail
bench=$1 make=$2 work=$3 domain=$4
short=${5:-}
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
fail=0
pair latency --count $lat_n -- --count $lat_n --rate 1000 || fail=1
pair latency-secure --count $lat_n --secure security bridge -- --count $lat_n --rate 1000 --secure security association || fail=1
n=$((10000 * rate_s))
pair rate-reliable --count $n -- --count $n --rate 10000 || fail=1
pair rate-best-effort --count $n --best-effort -- --count $n --rate 10000 --best-effort || true
p50=$(sed -nE 's/.*p50 ([0-9.]+) .*/\1/p' sub-latency.txt)
for ref in "continuous:$rtt50" "1 kHz:$rtt50k"; do
  awk -v a="$p50" -v r="${ref#*:}" -v n="${ref%%:*}" 'BEGIN{g=(a <= 1.5 * r / 2) ? "met" : "NOT met"; printf "goal median <= 1.5 x ddsperf half round trip (%s): %.1f us vs %.1f us: %s\n", n, a, 1.5 * r / 2, g}'
done
if [ $fail -ne 0 ]; then echo "dds bench: FAIL (loss on a reliable topic or a tool error)"; exit 1; fi
echo "dds bench: PASS"
