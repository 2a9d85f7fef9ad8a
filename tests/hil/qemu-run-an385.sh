#!/usr/bin/env bash
# lieact_hil --board m4f starts its image on mps2-an386; the Cortex-M3 controller image
# (fixed point) runs the same scenario on mps2-an385: this wrapper of qemu-run.sh swaps the
# machine and passes everything else through (hil_m3, tests/hil/CMakeLists.txt).
#   qemu-run-an385.sh <qemu-run.sh> <machine> <image> [word ...]
set -u
run=$1
shift
[ "$1" = "mps2-an386" ] && shift && set -- mps2-an385 "$@"
exec "$run" "$@"
