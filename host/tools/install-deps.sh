#!/usr/bin/env bash
# Installs the Debian packages lieact needs, idempotently: nothing is fetched when all are
# present. Usage: install-deps.sh   (needs root or sudo; Debian 12)
set -euo pipefail
packages=(
  cmake ninja-build g++ make valgrind
  gcc-arm-none-eabi libnewlib-arm-none-eabi libstdc++-arm-none-eabi-newlib qemu-system-arm qemu-system-x86
  g++-aarch64-linux-gnu qemu-user-static
  libeigen3-dev libcmocka-dev libbenchmark-dev liborocos-kdl-dev nlohmann-json3-dev
  clang-14 libclang-rt-14-dev rt-tests python3 ccache
  libmbedtls-dev libcli11-dev
  cyclonedds-dev cyclonedds-tools openssl
  iproute2 iputils-ping python3-matplotlib
  libopencv-dev opencv-data opencv-doc visp-images-data
)
root=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$root/build/logs"
log=$root/build/logs/install-deps.log
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
else
  # The package manager's own output goes to a log file; the terminal gets one line (and the
  # log's end when apt-get fails).
  sudo_cmd=()
  [ "$(id -u)" -eq 0 ] || sudo_cmd=(sudo)
  echo "install-deps: installing ${#missing[@]} packages (${missing[*]}); apt-get's output in $log"
  if ! { "${sudo_cmd[@]}" apt-get update -qq &&
         DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"; } \
       >"$log" 2>&1; then
    tail -n 30 "$log" >&2
    echo "install-deps: apt-get failed (whole output: $log)" >&2
    exit 1
  fi
  echo "install-deps: installed ${#missing[@]} packages"
fi
# Sources the board builds compile (Debian source packages, cached under build/_sources).
"$(dirname "$0")/fetch-sources.sh"
