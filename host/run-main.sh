#!/usr/bin/env bash
# The main job: the control task on the embedded default board (Cortex-M4F, QEMU mps2-an386),
# with the simulated RV-6S arm and gripper inside the firmware, driven by activation features
# the host streams over the board's UART (a target that moves, jumps and reverses; rejected and
# malformed input; a gripper move; a stop and a reset), then the timing and jitter report
# (the cycle on the Linux board at 1 ms and 7.11 ms with the cyclictest baseline, and
# instructions per cycle on the M4F under QEMU -icount). Ends in a short report; the full
# reports with plots are written to build/reports/main/.
#   host/run-main.sh
set -euo pipefail
cd "$(dirname "$0")/.."
host/tools/install-deps.sh
jobs=${LIEACT_JOBS:-$(nproc)}
echo "=== build: host tools (host preset) and the controller image (cortex-m4f preset)"
mkdir -p build
cmake --preset host >build/main-host.configure.log 2>&1 || { cat build/main-host.configure.log; exit 1; }
host/tools/build-progress.sh "host tools" build/logs/main-host.build.log \
  cmake --build --preset host -j "$jobs" --target lieact_hil lieact_timing lieact_keygen
cmake --preset cortex-m4f >build/main-m4f.configure.log 2>&1 || { cat build/main-m4f.configure.log; exit 1; }
host/tools/build-progress.sh "controller image" build/logs/main-m4f.build.log \
  cmake --build --preset cortex-m4f -j "$jobs" --target lieact_controller
grep -E "^ *(FLASH|RAM):" build/logs/main-m4f.build.log || true
out=build/reports/main
mkdir -p "$out"
# Wire v2 (docs/wire.md): the host and the image share a key made here once (mode 0600, in the
# build tree only); the image reads it and its boot counter (<key>.boot) over semihosting.
key=build/main-wire.key
[ -f "$key" ] || build/host/host/lieact_keygen "$key" 0x4c41a1a1 >/dev/null
echo "=== run: controller on QEMU mps2-an386, host streaming over UART0 (wire v2, key $key)"
status=0
build/host/host/lieact_hil --board m4f --qemu-run boards/cortex-m/qemu-run.sh \
  --image build/cortex-m4f/boards/apps/lieact_controller.elf --key "$key" --report "$out" || status=$?
echo "=== timing: the control cycle on this Linux machine at 1 ms and 7.11 ms next to cyclictest,"
echo "    and instructions per cycle of the M4F image under QEMU -icount"
build/host/host/lieact_timing --period-us 1000 --period-us 7110 --cycles 1000 --out "$out/timing" \
  --m4f-image build/cortex-m4f/boards/apps/lieact_controller.elf --qemu-run boards/cortex-m/qemu-run.sh || status=$?
echo "=== reports: $out/hil.md, $out/timing/timing.md (figures: *.svg, their data *.csv beside them)"
exit $status
