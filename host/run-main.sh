#!/usr/bin/env bash
# The main job: the control task on the embedded default board (Cortex-M4F, QEMU mps2-an386),
# with the simulated RV-6S arm and gripper inside the firmware, driven by activation features
# the host streams over the board's UART (a target that moves, jumps and reverses; rejected and
# malformed input; a gripper move; a stop and a reset). Ends in a short report; the full
# report with plots is written to build/reports/main/.
#   host/run-main.sh
set -euo pipefail
cd "$(dirname "$0")/.."
host/tools/install-deps.sh
jobs=${LIEACT_JOBS:-$(nproc)}
echo "=== build: host tools (host preset) and the controller image (cortex-m4f preset)"
mkdir -p build
cmake --preset host >build/main-host.configure.log 2>&1 || { cat build/main-host.configure.log; exit 1; }
cmake --build --preset host -j "$jobs" --target lieact_hil >/dev/null
cmake --preset cortex-m4f >build/main-m4f.configure.log 2>&1 || { cat build/main-m4f.configure.log; exit 1; }
cmake --build --preset cortex-m4f -j "$jobs" --target lieact_controller | grep -E "FLASH|RAM" || true
out=build/reports/main
mkdir -p "$out"
echo "=== run: controller on QEMU mps2-an386, host streaming over UART0"
status=0
build/host/host/lieact_hil --board m4f --qemu-run boards/cortex-m/qemu-run.sh \
  --image build/cortex-m4f/boards/apps/lieact_controller.elf --report "$out" || status=$?
echo "=== report: $out/hil.md (plots: $out/*.svg)"
exit $status
