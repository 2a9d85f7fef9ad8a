#!/usr/bin/env bash
# The main job. Until the control task lands (see the issues), it builds the firmware for the
# embedded default board (Cortex-M4F, QEMU mps2-an386) and runs the Lie-group demo image on
# it: exp/log, composition, BCH and distances of twists computed on the emulated board, with
# their errors, ending in a short report.
set -euo pipefail
cd "$(dirname "$0")/.."
host/tools/install-deps.sh
cmake --preset cortex-m4f >/dev/null
cmake --build --preset cortex-m4f --target lieact_lie_demo
exec boards/cortex-m/qemu-run.sh mps2-an386 build/cortex-m4f/boards/apps/lieact_lie_demo.elf
