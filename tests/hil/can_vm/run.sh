#!/usr/bin/env bash
# CAN HIL in a small x86-64 Linux VM (QEMU TCG): Debian's kernel and CAN modules, a busybox
# initramfs built here, lieact_gripper_sim (the CiA 402 node) and lieact_gripper_hil (the
# CANopen master: scenario + faults) on vcan0, then on two emulated SJA1000 controllers
# (kvaser_pci) on one emulated bus (master on can0, node on can1: frames really cross it),
# candump as the independent peer logging every frame, checked against the CiA 301 layout.
# The VM writes the verdict to the isa-debug-exit port: QEMU exits 1 (pass) or 3 (fail).
#
#   run.sh <CMake binary dir> <cache dir>
# Exit: 0 pass, 1 fail, 77 skipped (no qemu-system-x86_64, or the Debian packages could not
# be fetched into the cache).
set -euo pipefail
build=$(realpath "$1")
cache=$(mkdir -p "$2" && realpath "$2")
here=$(dirname "$(realpath "$0")")
command -v qemu-system-x86_64 >/dev/null || { echo "skip: no qemu-system-x86_64"; exit 77; }

# ---- Debian packages (cached) ----
fetch() {  # package name pattern
  ls "$cache"/$1_*.deb >/dev/null 2>&1 && return 0
  (cd "$cache" && apt-get download "$2" >/dev/null 2>&1) || return 1
}
kpkg=$(apt-cache depends linux-image-amd64 2>/dev/null | awk '/Depends: linux-image-/{print $2; exit}')
[ -n "$kpkg" ] || { echo "skip: no linux-image-amd64 in apt"; exit 77; }
kver=${kpkg#linux-image-}
modules="net/can/can.ko net/can/can-raw.ko drivers/net/can/dev/can-dev.ko drivers/net/can/vcan.ko
         drivers/net/can/sja1000/sja1000.ko drivers/net/can/sja1000/kvaser_pci.ko"
kdir="$cache/kernel-$kver"
if [ ! -f "$kdir/vmlinuz" ]; then  # keep only the kernel and the six CAN modules (not 400 MB)
  fetch "$kpkg" "$kpkg" || { echo "skip: cannot fetch $kpkg"; exit 77; }
  tmpk=$(mktemp -d)
  dpkg-deb -x "$cache"/"$kpkg"_*.deb "$tmpk"
  mkdir -p "$kdir"
  cp "$tmpk/boot/vmlinuz-$kver" "$kdir/vmlinuz"
  for m in $modules; do cp "$tmpk/lib/modules/$kver/kernel/$m" "$kdir/"; done
  rm -rf "$tmpk" "$cache"/"$kpkg"_*.deb
fi
if [ ! -x "$cache/cu/usr/bin/candump" ] || [ ! -x "$cache/bb/bin/busybox" ]; then
  fetch can-utils can-utils && fetch busybox-static busybox-static \
    || { echo "skip: cannot fetch can-utils / busybox-static"; exit 77; }
  mkdir -p "$cache/cu" "$cache/bb"
  dpkg-deb -x "$cache"/can-utils_*.deb "$cache/cu"
  dpkg-deb -x "$cache"/busybox-static_*.deb "$cache/bb"
fi
vmlinuz="$kdir/vmlinuz"

# ---- initramfs ----
root=$(mktemp -d)
trap 'rm -rf "$root"' EXIT
mkdir -p "$root"/{bin,usr/bin,lib,lib64,proc,sys,dev,tmp,modules}
cp "$cache/bb/bin/busybox" "$root/bin/busybox"
for m in $modules; do cp "$kdir/$(basename "$m")" "$root/modules/"; done
copy_bin() {  # binary: copy it and the shared libraries it needs
  cp "$1" "$root/usr/bin/"  # before busybox's /bin in PATH (its own ip cannot set a bitrate)
  ldd "$1" | awk '/=>/ {print $3} /ld-linux/ {print $1}' | while read -r lib; do
    [ -f "$lib" ] && cp -n "$lib" "$root/lib/" 2>/dev/null || true
  done
}
copy_bin "$build/host/lieact_gripper_sim"
copy_bin "$build/host/lieact_gripper_hil"
copy_bin "$cache/cu/usr/bin/candump"
[ -x "$build/tests/unit/test_hal_socketcan" ] && copy_bin "$build/tests/unit/test_hal_socketcan"
copy_bin /usr/sbin/ip
cp /lib64/ld-linux-x86-64.so.2 "$root/lib64/"
cp "$here/init.sh" "$root/init"
chmod +x "$root/init"
(cd "$root" && find . | "$cache/bb/bin/busybox" cpio -o -H newc 2>/dev/null | gzip -1) > "$cache/initramfs.cpio.gz"

# ---- boot ----
set +e
timeout 240 qemu-system-x86_64 -M pc -accel tcg -icount shift=1,sleep=off -cpu max -m 256 -nographic -nodefaults -serial stdio -no-reboot \
  -device isa-debug-exit,iobase=0xf4,iosize=0x04 \
  -object can-bus,id=canbus0 -device kvaser_pci,canbus=canbus0 -device kvaser_pci,canbus=canbus0 \
  -kernel "$vmlinuz" -initrd "$cache/initramfs.cpio.gz" -append "console=ttyS0 panic=-1 loglevel=4"
rc=$?
set -e
echo "qemu exit $rc"
[ $rc -eq 1 ] && exit 0
exit 1
