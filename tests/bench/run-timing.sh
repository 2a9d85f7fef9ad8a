#!/usr/bin/env bash
# The timing and jitter report (docs/timing.md): builds lieact_timing (host preset) and the
# Cortex-M4F controller image (cortex-m4f preset), runs the control cycle at 1 ms and 7.11 ms
# (the MXT cycle) for [cycles] cycles each (default 5000) with the cyclictest baseline, and the
# image under QEMU -icount shift=0 for instructions per cycle, and the MXT cycle (the Linux
# controller against lieact_mxt_sim over loopback, 1400 cycles). Writes build/reports/timing/.
# Numbers are reported, never asserted: exit non-zero only when a build or the tool fails.
#   tests/bench/run-timing.sh [cycles]
set -euo pipefail
cd "$(dirname "$0")/../.."
. tests/bench/progress.sh
cycles=${1:-5000}
out=build/reports/timing
jobs=${LIEACT_JOBS:-2}

cmake --preset host >/dev/null
bench_step "build: build/host --target lieact_timing lieact_controller lieact_mxt_sim -j"$jobs""
cmake --build build/host --target lieact_timing lieact_controller lieact_mxt_sim -j"$jobs"
m4f=()
if command -v arm-none-eabi-gcc >/dev/null 2>&1 && command -v qemu-system-arm >/dev/null 2>&1; then
  cmake --preset cortex-m4f >/dev/null
  bench_step "build: build/cortex-m4f --target lieact_controller -j"$jobs""
  cmake --build build/cortex-m4f --target lieact_controller -j"$jobs"
  m4f=(--m4f-image build/cortex-m4f/boards/apps/lieact_controller.elf --qemu-run boards/cortex-m/qemu-run.sh)
else
  echo "run-timing: arm-none-eabi-gcc or qemu-system-arm missing: QEMU section skipped" >&2
fi
rm -rf "$out"
mkdir -p "$out"
build/host/host/lieact_timing --period-us 1000 --period-us 7110 --cycles "$cycles" --out "$out" "${m4f[@]}" \
  --mxt-sim build/host/host/lieact_mxt_sim --mxt-controller build/host/boards/lieact_controller
