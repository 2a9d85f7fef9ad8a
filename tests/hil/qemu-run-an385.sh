#!/usr/bin/env bash
# lieact_hil --board m4f starts its image with `<qemu-run> mps2-an386 <image> [word ...]`; the
# Cortex-M3 controller image (fixed point) runs the same scenario on mps2-an385: this wrapper
# of boards/cortex-m/qemu-run.sh swaps the machine and passes everything else through (hil_m3,
# tests/hil/CMakeLists.txt): lieact_hil --board m4f --qemu-run tests/hil/qemu-run-an385.sh ...
set -u
run="$(cd "$(dirname "$0")/../../boards/cortex-m" && pwd)/qemu-run.sh"
[ "${1:-}" = "mps2-an386" ] && shift && set -- mps2-an385 "$@"
exec "$run" "$@"
