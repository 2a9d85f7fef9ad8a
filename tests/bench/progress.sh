# Sourced by the benchmark scripts. bench_step prints one progress line on stderr per step
# ("[12:03:41 run-motion-bench.sh] host: instructions per cycle"), so a long benchmark shows
# where it is while its report goes to stdout and its file.
bench_step() {
  printf '[%s %s] %s\n' "$(date -u +%H:%M:%S)" "${0##*/}" "$*" >&2
}
