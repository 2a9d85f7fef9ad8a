#!/usr/bin/env bash
# Perception and attention costs and recall (docs/perception.md):
#   tests/bench/run-perception-bench.sh [--frames N] [--eval-only]
# On Megamind.avi and vtest.avi (opencv-doc), each in one run per mode of lieact_attention:
#   - the full-frame baseline (the cascade on every whole frame, every frame),
#   - the attention pipeline with the NCC tracker (default) and with CamShift (and, on
#     Megamind.avi, with --exact-regions),
# and per frame p50/p99/max ms of both (wall clock and the thread's CPU time), the cost ratio,
# the recall of the pipeline's faces against the baseline's detections (IoU >= 0.5, a track
# counts; and on the persistent reference: the baseline's boxes of the same face over >= n frames)
# with where it is lost, the CPU time by stage, and the bottom-up motion activation alone (grey conversion +
# LK flow with ego-motion + clustering); then the workspace
# unit on the generated scenes (WORKSPACE_FRAMES frames, default 12): with and without
# attention, 1 and 2 worker threads.
# Writes build/reports/perception-bench.md and prints it. The machine's load matters: the
# numbers are wall-clock per frame on one core (OpenCV's own threads limited to 1).
set -euo pipefail
cd "$(dirname "$0")/../.."
. tests/bench/progress.sh
frames=""
eval_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) frames="--frames $2"; shift 2 ;;
    --eval-only) eval_only=1; shift ;;  # evaluate the runs of the last benchmark again
    *) echo "usage: $0 [--frames N] [--eval-only]" >&2; exit 2 ;;
  esac
done
cmake --preset host >/dev/null
bench_step "build: --preset host -j2 --target lieact_attention lieact_workspace_bench"
cmake --build --preset host -j2 --target lieact_attention lieact_workspace_bench >/dev/null
tool=build/host/host/lieact_attention
data=$(dpkg -L opencv-doc | grep '/examples/data/Megamind.avi$' | xargs dirname)
work=build/reports/perception-runs
out=build/reports/perception-bench.md
mkdir -p "$work"
export OPENCV_FOR_THREADS_NUM=1
{
  bench_step "Perception benchmark ($(date -u +%Y-%m-%d), $(nproc) cores, OpenCV $(dpkg-query -W -f='${Version}' libopencv-dev))"
  echo "## Perception benchmark ($(date -u +%Y-%m-%d), $(nproc) cores, OpenCV $(dpkg-query -W -f='${Version}' libopencv-dev))"
  echo
  for v in Megamind vtest; do
    if [ $eval_only = 0 ]; then
      "$tool" --video "$data/$v.avi" --out "$work/$v-full" --full-frame --no-video --quiet $frames
      "$tool" --video "$data/$v.avi" --out "$work/$v-ncc" --tracker ncc --no-video --quiet $frames
      "$tool" --video "$data/$v.avi" --out "$work/$v-camshift" --tracker camshift --no-video --quiet $frames
    fi
    python3 tests/bench/perception_eval.py "$work/$v-full" "$work/$v-ncc" "$v.avi: attention pipeline, NCC tracker"
    python3 tests/bench/perception_eval.py "$work/$v-full" "$work/$v-camshift" "$v.avi: attention pipeline, CamShift tracker" |
      grep -E '^###|attention pipeline \(total\)|^recall|^cost|^detection'
    echo
    if [ "$v" = Megamind ]; then
      [ $eval_only = 1 ] || "$tool" --video "$data/$v.avi" --out "$work/$v-exact" --exact-regions --no-video --quiet $frames
      python3 tests/bench/perception_eval.py "$work/$v-full" "$work/$v-exact" "$v.avi: attention pipeline, NCC tracker, --exact-regions" |
        grep -E '^###|attention pipeline \(total\)|^recall|^cost'
      echo
    fi
  done
  bench_step "Workspace unit (generated scenes, tests/unit/vision/workspace.cpp's scenario)"
  echo "### Workspace unit (generated scenes, tests/unit/vision/workspace.cpp's scenario)"
  echo
  if [ $eval_only = 0 ]; then build/host/host/lieact_workspace_bench "$data" "${WORKSPACE_FRAMES:-12}" | tee "$work/workspace.md"
  else cat "$work/workspace.md"; fi
} | tee "$out"
echo "written: $out" >&2
