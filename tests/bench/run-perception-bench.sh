#!/usr/bin/env bash
# Perception and attention costs and recall (docs/perception.md):
#   tests/bench/run-perception-bench.sh [--frames N]
# On Megamind.avi and vtest.avi (opencv-doc), each in one run per mode of lieact_attention:
#   - the full-frame baseline (the cascade on every whole frame, every frame),
#   - the attention pipeline with the NCC tracker (default) and with CamShift,
# and per frame p50/p99/max ms of both, the cost ratio, the recall of the pipeline's faces
# against the baseline's detections (IoU >= 0.5, a track counts), and the bottom-up motion
# activation alone (grey conversion + LK flow with ego-motion + clustering); then the workspace
# unit on the generated scenes (WORKSPACE_FRAMES frames, default 12): with and without
# attention, 1 and 2 worker threads.
# Writes build/reports/perception-bench.md and prints it. The machine's load matters: the
# numbers are wall-clock per frame on one core (OpenCV's own threads limited to 1).
set -euo pipefail
cd "$(dirname "$0")/../.."
frames=""
while [ $# -gt 0 ]; do
  case "$1" in
    --frames) frames="--frames $2"; shift 2 ;;
    *) echo "usage: $0 [--frames N]" >&2; exit 2 ;;
  esac
done
cmake --preset host >/dev/null
cmake --build --preset host -j2 --target lieact_attention lieact_workspace_bench >/dev/null
tool=build/host/host/lieact_attention
data=$(dpkg -L opencv-doc | grep '/examples/data/Megamind.avi$' | xargs dirname)
work=build/reports/perception-runs
out=build/reports/perception-bench.md
mkdir -p "$work"
export OPENCV_FOR_THREADS_NUM=1
{
  echo "## Perception benchmark ($(date -u +%Y-%m-%d), $(nproc) cores, OpenCV $(dpkg-query -W -f='${Version}' libopencv-dev))"
  echo
  for v in Megamind vtest; do
    "$tool" --video "$data/$v.avi" --out "$work/$v-full" --full-frame --no-video --quiet $frames
    "$tool" --video "$data/$v.avi" --out "$work/$v-ncc" --tracker ncc --no-video --quiet $frames
    "$tool" --video "$data/$v.avi" --out "$work/$v-camshift" --tracker camshift --no-video --quiet $frames
    python3 tests/bench/perception_eval.py "$work/$v-full" "$work/$v-ncc" "$v.avi: attention pipeline, NCC tracker"
    python3 tests/bench/perception_eval.py "$work/$v-full" "$work/$v-camshift" "$v.avi: attention pipeline, CamShift tracker" |
      grep -E '^###|attention pipeline \(total\)|^recall|^cost'
    echo
  done
  echo "### Workspace unit (generated scenes, tests/unit/workspace.cpp's scenario)"
  echo
  build/host/host/lieact_workspace_bench "$data" "${WORKSPACE_FRAMES:-12}"
} | tee "$out"
echo "written: $out" >&2
