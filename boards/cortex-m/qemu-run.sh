#!/usr/bin/env bash
# Runs a board image under QEMU with semihosting, as CMAKE_CROSSCOMPILING_EMULATOR does:
#   qemu-run.sh <machine> <image.elf> [word ...]
# The words go to the image's semihosting command line (e.g. seed=5 scale=10); the image's
# semihosting console goes to stdout, QEMU's own messages to stderr.
# Exit status: the image's own (semihosting exit), 124 on timeout, 125 when QEMU logged guest
# errors (-d guest_errors must stay clean). LIEACT_QEMU_TIMEOUT overrides the 300 s limit,
# LIEACT_QEMU_ICOUNT=<shift>[,<suboptions>] runs with -icount shift=<shift>[,...] for repeatable
# tick counts (e.g. 3,sleep=off: the idle guest's clock jumps to its next timer instead of
# following host time; lieact_hil uses that with the image's idle_spin=, docs/hil.md).
# LIEACT_QEMU_UART=<spec> attaches the first UART (UART0 on mps2) to a QEMU character device
# instead of none; <spec> is any `-serial` argument, e.g. unix:/tmp/x.sock (QEMU connects to
# a listening unix socket), unix:/tmp/x.sock,server=on,wait=off, tcp:127.0.0.1:5555, pty,
# chardev:<id>. The semihosting console stays on stdio either way. LIEACT_QEMU_NIC=<spec>
# gives the board a network interface (`-nic <spec>`, e.g.
# tap,ifname=tap0,script=no,downscript=no,model=lan9118 inside a network namespace, or QEMU's
# user-mode network with a UDP port of loopback forwarded to the board,
# user,model=lan9118,net=10.0.2.0/24,ipv6=off,hostfwd=udp:127.0.0.1:<port>-10.0.2.15:5700,
# as lieact_hil --link udp gives it).
set -u
machine=$1
image=$2
shift 2
log=$(mktemp "${TMPDIR:-/tmp}/lieact-qemu.XXXXXX")
trap 'rm -f "$log"' EXIT
icount=()
if [ -n "${LIEACT_QEMU_ICOUNT:-}" ]; then icount=(-icount "shift=${LIEACT_QEMU_ICOUNT}"); fi
args="$*"
serial=(-serial none)
if [ -n "${LIEACT_QEMU_UART:-}" ]; then serial=(-serial "${LIEACT_QEMU_UART}"); fi
nic=()
if [ -n "${LIEACT_QEMU_NIC:-}" ]; then nic=(-nic "${LIEACT_QEMU_NIC}"); fi
timeout --foreground "${LIEACT_QEMU_TIMEOUT:-300}" qemu-system-arm -M "$machine" -nographic -monitor none \
  "${serial[@]}" "${nic[@]}" "${icount[@]}" -chardev stdio,id=semihosting,signal=off \
  -semihosting-config "enable=on,target=native,chardev=semihosting,arg=${image##*/}${args:+,arg=${args// /,arg=}}" \
  -d guest_errors -D "$log" -kernel "$image"
rc=$?
if [ -s "$log" ]; then
  echo "qemu-run: QEMU reported guest errors:" >&2
  head -n 20 "$log" >&2
  [ "$rc" -eq 0 ] && rc=125
fi
exit "$rc"
