#!/bin/busybox sh
# PID 1 of the CAN HIL VM (tests/hil/can_vm/run.sh).
/bin/busybox --install -s /bin
export PATH=/usr/bin:/bin LD_LIBRARY_PATH=/lib
mount -t proc proc /proc
mount -t sysfs sys /sys
mount -t devtmpfs dev /dev
for m in can can-raw can-dev vcan sja1000 kvaser_pci; do insmod /modules/$m.ko || echo "insmod $m failed"; done
result=0
/usr/bin/ip -br link
# iproute2 by path: busybox sh prefers its own applets (whose ip cannot set a bitrate).
# run_pair <master interface> <node interface>
run_pair() {
  candump -L "$1" > "/tmp/$1.log" &
  dump=$!
  lieact_gripper_sim --if "$2" --seconds 120 --object 30000@0 > "/tmp/sim_$2.log" 2>&1 &
  sim=$!
  sleep 0.2
  echo "=== master on $1, node on $2"
  lieact_gripper_hil --if "$1" || result=1
  kill "$sim"; sleep 0.3; kill "$dump"; sleep 0.2
  cat "/tmp/sim_$2.log"
  lieact_gripper_hil --check "/tmp/$1.log" || result=1
}
# run_control: the control task (ControlLoop + ControlTask) with the CANopen gripper on vcan0:
# the scenario and the faults heartbeat lost, SDO abort, EMCY, following error, refused set-point,
# bus-off; candump checks every frame
run_control() {
  candump -L vcan0 > /tmp/control.log &
  dump=$!
  lieact_gripper_sim --if vcan0 --seconds 120 --object 30000@0 > /tmp/sim_control.log 2>&1 &
  sim=$!
  sleep 0.2
  echo "=== control task, gripper on vcan0"
  lieact_gripper_hil --if vcan0 --control || result=1
  kill "$sim"; sleep 0.3; kill "$dump"; sleep 0.2
  cat /tmp/sim_control.log
  lieact_gripper_hil --check /tmp/control.log || result=1
}
# vcan0 with MTU 72 (CAN FD), vcan1 with MTU 16 (classic only) for the FD cases
/usr/bin/ip link add dev vcan0 type vcan && /usr/bin/ip link set vcan0 mtu 72 up && \
  /usr/bin/ip link add dev vcan1 type vcan && /usr/bin/ip link set vcan1 mtu 16 up || result=1
if [ -x /usr/bin/test_hal_socketcan ]; then  # the CanBus contract on SocketCanBus over vcan0
  echo "=== CanBus contract on vcan0"
  test_hal_socketcan || result=1
fi
run_pair vcan0 vcan0 && run_control || result=1
/usr/bin/ip link set can0 type can bitrate 500000 && /usr/bin/ip link set can0 up && \
  /usr/bin/ip link set can1 type can bitrate 500000 && /usr/bin/ip link set can1 up || result=1
# The CanBus contract is not run on the SJA1000 pair: QEMU 7.2's emulated SJA1000 delivered an
# extended (29-bit) data frame as identifier 0, DLC 0 (docs/gripper.md); CANopen uses 11-bit
# identifiers only, which cross the pair intact (the gripper pass below checks every frame).
echo "=== SocketCanBus netlink restart on can0"
LIEACT_SOCKETCAN_CONTROLLER=can0 test_hal_socketcan || result=1
/usr/bin/ip -details link show can0 | grep -o "restart-ms [0-9]*"
run_pair can0 can1 || result=1
echo "CAN HIL result $result"
if [ "$result" = 0 ]; then printf '\000' | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null
else printf '\001' | dd of=/dev/port bs=1 seek=244 count=1 2>/dev/null; fi
poweroff -f
