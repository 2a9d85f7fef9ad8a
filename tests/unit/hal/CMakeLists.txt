# HAL: one contract suite per interface (tests/unit/hal/hal_contract/*.hpp), run against every
# backend that implements it — the simulators everywhere (host and boards), the POSIX backends
# on the host — plus the simulators' own closed-form checks and the cmocka mocks (host).
set(_hal_contract_sources hal_contract_clock.cpp hal_contract_serial.cpp hal_contract_can.cpp
    hal_contract_datagram.cpp hal_contract_arm.cpp hal_contract_gripper.cpp)
set(_hal_libs lieact::hal_sim lieact::hal_canopen lieact::hal_mxt)
if(TARGET lieact_hal_posix)
  list(APPEND _hal_libs lieact::hal_posix)
endif()
lieact_add_suite(test_hal_contract SOURCES ${_hal_contract_sources} LIBS ${_hal_libs} TIMEOUT 300)
lieact_add_suite(test_hal_sim SOURCES hal_sim_arm.cpp hal_sim_devices.cpp LIBS lieact::hal_sim TIMEOUT 300)
if(TARGET lieact_hal_posix)
  lieact_add_suite(test_hal_posix HOST_ONLY SOURCES hal_posix.cpp LIBS lieact::hal_posix TIMEOUT 120)
endif()
if(TARGET lieact_hal_mock)
  lieact_add_suite(test_hal_mock HOST_ONLY SOURCES hal_mock.cpp LIBS lieact::hal_mock TIMEOUT 60)
endif()
lieact_add_suite(test_hal_wire_link SOURCES hal_wire_link.cpp LIBS lieact::hal_sim TIMEOUT 120)
# CANopen: frame layout, SDO client/server, master + gripper node scenarios (in-memory bus).
lieact_add_suite(test_hal_canopen SOURCES canopen_frames.cpp canopen_sdo.cpp canopen_gripper.cpp
  LIBS lieact::hal_sim lieact::hal_canopen TIMEOUT 120)
if(TARGET lieact_hal_socketcan)
  lieact_add_suite(test_hal_socketcan HOST_ONLY SOURCES hal_socketcan.cpp LIBS lieact::hal_socketcan TIMEOUT 60)
endif()
# bxCAN driver against the RM0090 register model (host; the driver itself also builds for the boards).
lieact_add_suite(test_hal_bxcan HOST_ONLY SOURCES hal_bxcan.cpp LIBS lieact::hal_sim lieact::hal_bxcan TIMEOUT 60)
# MXT protocol and backend (hal/mxt): codec against hand-built datagrams, the backend against
# the controller model under seeded faults. Host and boards.
lieact_add_suite(test_hal_mxt SOURCES hal_mxt.cpp LIBS lieact::hal_sim lieact::hal_mxt TIMEOUT 120)
# The controller images' own IPv4 stack (hal/ipv4) against frames built by hand (its own RFC 1071
# checksum, literal Linux frames), two stacks back to back, a seeded flood of mutated frames and
# the DatagramSocket contract. Host and boards (FIXED: the M3, whose production image runs it, too).
lieact_add_suite(test_hal_ipv4 FIXED SOURCES hal_ipv4.cpp LIBS lieact::hal_ipv4 TIMEOUT 60)
# The backend on fixed point (the Cortex-M3 image): the integer binary32 conversions against the
# platform's (host: x86 long double, 400 000 seeded values; boards: double and libgcc's soft
# float, 40 000; FIXED: the M3 runs it) and the edge cases, MxtArm<LieFixed> against the model. Host about
# 0.2 s; boards (QEMU) a few seconds.
lieact_add_suite(test_hal_mxt_fixed FIXED SOURCES hal_mxt_fixed.cpp LIBS lieact::hal_sim lieact::hal_mxt TIMEOUT 120)
# Wire v2 authenticated session: host and boards (the M4F full set); needs lieact::mbedcrypto
# (Debian's libmbedcrypto on the host, the board library built from the fetched sources).
if(TARGET lieact::mbedcrypto)
  # The unchanged v1 WireLink on an authenticated link (hal/session_port.hpp).
  lieact_add_suite(test_hal_session_port SOURCES hal_session_port.cpp LIBS lieact::hal_sim lieact::mbedcrypto TIMEOUT 120)
endif()
