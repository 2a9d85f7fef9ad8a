#!/usr/bin/env bash
# Runs the host HIL driver given as $1 with the remaining arguments, after checking that the
# host preset built it (the board presets cannot build host tools themselves).
set -euo pipefail
tool=$1; shift
if [ ! -x "$tool" ]; then
  echo "run-hil: $tool not found: build the host preset first (cmake --preset host && cmake --build --preset host; tests/run.sh does this before the board presets)" >&2
  exit 1
fi
exec "$tool" "$@"
