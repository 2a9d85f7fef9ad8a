#!/usr/bin/env bash
# The test command: installs what it needs, then configures, builds and tests every preset.
#   tests/run.sh [preset ...]     (default: all; LIEACT_JOBS overrides the parallelism)
# host and cortex-m4f run every suite (smaller default case counts on the board; the HIL runs on
# both); host-asan (at -O1) every suite except the NO_SANITIZE arithmetic ones and hil_linux_loaded
# (hil_linux beside two CPU hogs: the same code as hil_linux, which it runs; 65 s); cortex-m3 the
# fixed-point and SMOKE suites and the float-free image check (LIEACT_TEST_SET=fixed);
# stm32f405 (same core as cortex-m4f) and aarch64-linux the SMOKE suites (LIEACT_TEST_SET=smoke);
# host-fuzz runs every decoder's libFuzzer target for a bounded count (LIEACT_FUZZ_RUNS).
# Builds carry line tables only (LIEACT_DEBUG_INFO=lines, -g1): backtraces and sanitizer
# reports keep file:line, compile time drops by about a third; compilers run through ccache.
set -euo pipefail
cd "$(dirname "$0")/.."
host/tools/install-deps.sh
presets=("$@")
[ ${#presets[@]} -gt 0 ] || presets=(host host-asan host-fuzz cortex-m4f cortex-m3 stm32f405 aarch64-linux)
mkdir -p build
jobs=${LIEACT_JOBS:-$(nproc)}
# ccache (installed by install-deps.sh) keeps compiled objects across runs on the same machine.
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_C_COMPILER_LAUNCHER=ccache -DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
failed=()
for p in "${presets[@]}"; do
  echo "=== preset $p: configure + build"
  start=$(date +%s)
  if ! cmake --preset "$p" -DLIEACT_DEBUG_INFO=lines "${launcher[@]}" >"build/$p.configure.log" 2>&1; then
    cat "build/$p.configure.log"; failed+=("$p(configure)"); continue
  fi
  rm -f "build/$p.configure.log"
  if ! cmake --build --preset "$p" -j "$jobs"; then failed+=("$p(build)"); continue; fi
  echo "=== preset $p: test"
  if ! ctest --preset "$p" -j "$jobs"; then failed+=("$p(test)"); fi
  echo "=== preset $p: $(( $(date +%s) - start )) s"
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "FAILED presets: ${failed[*]}"
  exit 1
fi
echo "all presets passed: ${presets[*]}"
