# Hardware-in-the-loop: the controller (control task + simulated arm and gripper) driven by the
# host tool lieact_hil over its byte stream: the Linux controller process natively (host
# preset), and the Cortex-M4F image under QEMU with UART0 on a unix socket (cortex-m4f preset,
# using the lieact_hil the host preset built). RUN_SERIAL: both run in real time.
# Both boards run wire v2 (docs/wire.md) under a key lieact_keygen makes at test time (hil_key
# on the host preset, hil_key_m4f on cortex-m4f: fixtures; the keys live in the build tree
# only, mode 0600; the M4F image's boot counter beside its key).
set(_hil_link --insecure-v1)
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_keygen AND TARGET lieact_host_secure_link)
  set(_hil_key ${CMAKE_BINARY_DIR}/tests/hil/hil.key)
  set(_hil_key_b ${CMAKE_BINARY_DIR}/tests/hil/other.key)
  add_test(NAME hil_key
    COMMAND sh -c "rm -f '${_hil_key}' '${_hil_key_b}' && '$<TARGET_FILE:lieact_keygen>' '${_hil_key}' 0x4c410001 && '$<TARGET_FILE:lieact_keygen>' '${_hil_key_b}' 0x4c410002")
  set_tests_properties(hil_key PROPERTIES FIXTURES_SETUP hil_key)
  set(_hil_link --key ${_hil_key})
endif()
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_hil AND TARGET lieact_controller)
  add_test(NAME hil_linux
    COMMAND lieact_hil --board linux --controller $<TARGET_FILE:lieact_controller> ${_hil_link}
            --report ${CMAKE_BINARY_DIR}/reports/hil-linux)
  set_tests_properties(hil_linux PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
  # The same beside two CPU hogs, 2 runs (docs/hil.md, "Under load"; 10 by hand).
  add_test(NAME hil_linux_loaded
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-loaded.sh 2 $<TARGET_FILE:lieact_hil> --board linux
            --controller $<TARGET_FILE:lieact_controller> ${_hil_link})
  set_tests_properties(hil_linux_loaded PROPERTIES TIMEOUT 400 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS under load")
  # The controller killed 3 s into the scenario: lieact_hil ends with one line, exit 3, the
  # checks and the report of what it received (run-killed.sh; about 10 s).
  add_test(NAME hil_linux_controller_killed
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-killed.sh 3 $<TARGET_FILE:lieact_hil> --board linux
            --controller $<TARGET_FILE:lieact_controller> ${_hil_link})
  set_tests_properties(hil_linux_controller_killed PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE
                       PASS_REGULAR_EXPRESSION "run-killed: PASS")
  if(_hil_key)
    set_tests_properties(hil_linux hil_linux_loaded hil_linux_controller_killed PROPERTIES FIXTURES_REQUIRED hil_key)
    # Wire v2 refuses the wrong peers and frames: a v1 host and a host with another key
    # against the v2 controller (the arm never moves), then forged, replayed and reordered
    # frames of the right host; the controller's counters and status frames name the refusals.
    add_test(NAME hil_linux_v2_refused
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-v2-refused.sh $<TARGET_FILE:lieact_stream>
              ${_hil_key} ${_hil_key_b} linux $<TARGET_FILE:lieact_controller>)
    set_tests_properties(hil_linux_v2_refused PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE FIXTURES_REQUIRED hil_key
                         PASS_REGULAR_EXPRESSION "run-v2-refused: PASS")
  endif()
endif()

# The simulator's XYZ feedback against forward kinematics of the RV-6S DH table, from the
# bytes of the public layout (tests/hil/mxt_sim_xyz.py; loopback, under 2 s).
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_mxt_sim)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_Interpreter_FOUND)
    add_test(NAME mxt_sim_xyz_feedback
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/mxt_sim_xyz.py $<TARGET_FILE:lieact_mxt_sim>
              ${PROJECT_SOURCE_DIR}/host/data/robots/mitsubishi_rv6s.json)
    set_tests_properties(mxt_sim_xyz_feedback PROPERTIES TIMEOUT 60 PASS_REGULAR_EXPRESSION "mxt_sim_xyz: PASS" LABELS mxt)
  endif()
endif()

# MXT: the Linux controller drives lieact_mxt_sim over loopback (tests/hil/run-mxt.sh,
# docs/hil.md "MXT runs"): the HIL scenario, then one fault run each (about 3.5 s of 420
# controller cycles at 7.11 ms): name, expected end, simulator fault options.
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_hil AND TARGET lieact_controller AND TARGET lieact_mxt_sim)
  set(_mxt_run ${CMAKE_CURRENT_SOURCE_DIR}/run-mxt.sh)
  string(REPLACE ";" " " _hil_link_env "${_hil_link}")  # one variable for the script
  add_test(NAME hil_linux_mxt
    COMMAND ${_mxt_run} hil $<TARGET_FILE:lieact_mxt_sim> $<TARGET_FILE:lieact_hil> $<TARGET_FILE:lieact_controller>
            ${CMAKE_BINARY_DIR}/reports/hil-linux-mxt)
  set_tests_properties(hil_linux_mxt PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "run-mxt: PASS"
                       ENVIRONMENT "LIEACT_HIL_LINK=${_hil_link_env}")
  if(_hil_key)
    set_tests_properties(hil_linux_mxt PROPERTIES FIXTURES_REQUIRED hil_key)
  endif()
  set(_mxt_faults
    "drop_1pct|continue|--drop,0.01"
    "drop_10pct|drops|--drop,0.10"
    "drop_burst_2|continue|--drop-burst,2@200"
    "drop_burst_4|lost|--drop-burst,4@200"
    "delay_1_cycle|continue|--delay-cycles,1"
    "delay_3_cycles|lost|--delay-cycles,3"
    "late_25ms|lost|--late-us,25000"
    "duplicate|continue|--duplicate,0.2"
    "reorder|continue|--reorder,0.1"
    "corrupt|continue|--corrupt,0.05"
    "killed|killed|--exit-after,200"
    "silent|lost|--silent-after,200"
    "refused|refused|--speed-scale,0.02")
  foreach(_f ${_mxt_faults})
    string(REPLACE "|" ";" _parts "${_f}")
    list(GET _parts 0 _name)
    list(GET _parts 1 _expect)
    list(GET _parts 2 _opts)
    string(REPLACE "," ";" _opts "${_opts}")
    add_test(NAME hil_mxt_${_name}
      COMMAND ${_mxt_run} fault $<TARGET_FILE:lieact_mxt_sim> $<TARGET_FILE:lieact_controller>
              ${CMAKE_BINARY_DIR}/reports/mxt-faults ${_name} 420 ${_expect} ${_opts})
    set_tests_properties(hil_mxt_${_name} PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE LABELS mxt PASS_REGULAR_EXPRESSION "run-mxt: PASS")
  endforeach()
  # XYZ moves (--robot mxt:<ip>:<port>:xyz, docs/mxt.md): the HIL scenario, one fault run that
  # continues and the refusal, with every move the simulator logs an XYZ pose.
  add_test(NAME hil_linux_mxt_xyz
    COMMAND ${_mxt_run} hil $<TARGET_FILE:lieact_mxt_sim> $<TARGET_FILE:lieact_hil> $<TARGET_FILE:lieact_controller>
            ${CMAKE_BINARY_DIR}/reports/hil-linux-mxt-xyz)
  set_tests_properties(hil_linux_mxt_xyz PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "run-mxt: PASS"
                       ENVIRONMENT "LIEACT_HIL_LINK=${_hil_link_env};LIEACT_MXT_MODE=xyz")
  if(_hil_key)
    set_tests_properties(hil_linux_mxt_xyz PROPERTIES FIXTURES_REQUIRED hil_key)
  endif()
  foreach(_f "drop_1pct|continue|--drop,0.01" "refused|refused|--speed-scale,0.02")
    string(REPLACE "|" ";" _parts "${_f}")
    list(GET _parts 0 _name)
    list(GET _parts 1 _expect)
    list(GET _parts 2 _opts)
    string(REPLACE "," ";" _opts "${_opts}")
    add_test(NAME hil_mxt_xyz_${_name}
      COMMAND ${_mxt_run} fault $<TARGET_FILE:lieact_mxt_sim> $<TARGET_FILE:lieact_controller>
              ${CMAKE_BINARY_DIR}/reports/mxt-faults-xyz ${_name} 420 ${_expect} ${_opts})
    set_tests_properties(hil_mxt_xyz_${_name} PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE LABELS mxt PASS_REGULAR_EXPRESSION "run-mxt: PASS"
                         ENVIRONMENT "LIEACT_MXT_MODE=xyz")
  endforeach()
endif()

if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact_controller)
  set(LIEACT_HOST_TOOLS_DIR "${PROJECT_SOURCE_DIR}/build/host/host" CACHE PATH
      "Directory of the host preset's tools (lieact_hil drives the board image)")
  # Wire v2 (docs/wire.md, "Wire v2 on the M4F image"): a key the host preset's lieact_keygen
  # makes at test time in this build tree (mode 0600), with the image's boot counter beside it.
  set(_m4f_key ${CMAKE_BINARY_DIR}/tests/hil/m4f.key)
  set(_m4f_key_b ${CMAKE_BINARY_DIR}/tests/hil/m4f-other.key)
  add_test(NAME hil_key_m4f
    COMMAND sh -c "rm -f '${_m4f_key}' '${_m4f_key}.boot' '${_m4f_key_b}' && '${LIEACT_HOST_TOOLS_DIR}/lieact_keygen' '${_m4f_key}' 0x4c410004 && '${LIEACT_HOST_TOOLS_DIR}/lieact_keygen' '${_m4f_key_b}' 0x4c410005")
  set_tests_properties(hil_key_m4f PROPERTIES FIXTURES_SETUP hil_key_m4f)
  add_test(NAME hil_m4f
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_hil
            --board m4f --qemu-run ${LIEACT_QEMU_RUN} --image $<TARGET_FILE:lieact_controller> --key ${_m4f_key}
            --report ${CMAKE_BINARY_DIR}/reports/hil-m4f)
  set_tests_properties(hil_m4f PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS"
                       FIXTURES_REQUIRED hil_key_m4f)
  # The refusals on the M4F over UART0: a v1 host, a wrong key, forged / replayed / reordered
  # frames (about 20 s).
  add_test(NAME hil_m4f_v2_refused
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${CMAKE_CURRENT_SOURCE_DIR}/run-v2-refused.sh
            ${LIEACT_HOST_TOOLS_DIR}/lieact_stream ${_m4f_key} ${_m4f_key_b} m4f ${LIEACT_QEMU_RUN}
            $<TARGET_FILE:lieact_controller>)
  set_tests_properties(hil_m4f_v2_refused PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE FIXTURES_REQUIRED hil_key_m4f
                       PASS_REGULAR_EXPRESSION "run-v2-refused: PASS")
  # The same beside two CPU hogs (run-loaded.sh, 1 run), on the idle clock as hil_m4f:
  # 3 of 3 passed on 2026-12-24 (57-69 s each, every flood's stop 0-14.4 ms; docs/hil.md
  # "Under load"). DISABLED for CI time only (the whole test command's 45 min; the M3's
  # hil_m3_loaded is the loaded UART run in CI, hil_m4f_udp_loaded the M4F's loaded one);
  # ctest -R hil_m4f_loaded after removing DISABLED. (Its earlier form, the instruction clock
  # over UART, lagged: the UART moves one byte per QEMU main-loop iteration.)
  add_test(NAME hil_m4f_loaded
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-loaded.sh 1 ${LIEACT_HOST_TOOLS_DIR}/lieact_hil
            --board m4f --qemu-run ${LIEACT_QEMU_RUN} --image $<TARGET_FILE:lieact_controller> --key ${_m4f_key})
  set_tests_properties(hil_m4f_loaded PROPERTIES TIMEOUT 1500 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS under load"
                       FIXTURES_REQUIRED hil_key_m4f DISABLED TRUE)
  # The same scenario and checks over UDP (docs/hil.md, "The UDP link"): the image's link=udp
  # through the emulated LAN9118 + lwIP, QEMU's user-mode network forwarding one UDP port of
  # 127.0.0.1 to the board (10.0.2.15), one wire frame per datagram; the instruction clock
  # (-icount shift=2,sleep=off, idle delay loop). Idle (20-40 s), and beside two CPU hogs
  # (1 run in CI; 36 s alone, 82-250 s at a load average of 9-15; 15 of 15: docs/hil.md).
  set(LIEACT_HIL_UDP_SHIFT 2 CACHE STRING "lieact_hil --icount-shift of the UDP HIL tests (docs/hil.md)")
  set(_m4f_udp ${LIEACT_HOST_TOOLS_DIR}/lieact_hil --board m4f --qemu-run ${LIEACT_QEMU_RUN}
      --image $<TARGET_FILE:lieact_controller> --key ${_m4f_key} --link udp --m4f-clock instructions
      --icount-shift ${LIEACT_HIL_UDP_SHIFT})
  add_test(NAME hil_m4f_udp
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${_m4f_udp} --report ${CMAKE_BINARY_DIR}/reports/hil-m4f-udp)
  set_tests_properties(hil_m4f_udp PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS"
                       FIXTURES_REQUIRED hil_key_m4f)
  # The board dies (its QEMU killed) 3 s into the scenario: one line, exit 3, checks and
  # report (run-killed.sh; about 15 s).
  add_test(NAME hil_m4f_udp_board_killed COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-killed.sh 3 ${_m4f_udp})
  set_tests_properties(hil_m4f_udp_board_killed PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE
                       PASS_REGULAR_EXPRESSION "run-killed: PASS" FIXTURES_REQUIRED hil_key_m4f)
  add_test(NAME hil_m4f_udp_loaded COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-loaded.sh 1 ${_m4f_udp})
  set_tests_properties(hil_m4f_udp_loaded PROPERTIES TIMEOUT 1500 RUN_SERIAL TRUE
                       PASS_REGULAR_EXPRESSION "lieact_hil: PASS under load" FIXTURES_REQUIRED hil_key_m4f)
  # The end-to-end DDS run with the M4F image as the controller (bridge to its UART); about 12 s.
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME hil_assoc_dds_m4f
      COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/assoc_dds_e2e.py
              ${LIEACT_HOST_TOOLS_DIR}/lieact_assoc ${LIEACT_HOST_TOOLS_DIR}/lieact_bridge $<TARGET_FILE:lieact_controller>
              ${PROJECT_SOURCE_DIR}/tests/unit/host/data/assoc/visual_target.cfg ${CMAKE_CURRENT_BINARY_DIR}/assoc_dds_m4f ${LIEACT_DDS_DOMAIN_4}
              --m4f ${LIEACT_QEMU_RUN})
    set_tests_properties(hil_assoc_dds_m4f PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)
  endif()
endif()

# The Cortex-M3 image (fixed point, controller_node_fixed.hpp, wire v1): the M4F scenario on
# mps2-an385 through qemu-run-an385.sh, paced by controller time, at the MXT period (7.11 ms).
# hil_m3: over UART0 on the idle clock, as hil_m4f (-icount shift=3, 8 ns per instruction, WFI:
# the idle board's time follows host time), about 35-50 s; beside two CPU hogs
# (hil_m3_loaded, 1 run) 45-50 s; 1 + 3 of 3 loaded passed on 2026-12-24 (docs/fixed_point.md,
# "The M3 HIL over UART"). On this clock a starved QEMU makes cycles late (overruns and a few
# missed deadlines in the report, not checked here): the cycle's timing on the M3 is asserted
# by instruction counts (tests/bench) and the UDP runs on the instruction clock below.
# hil_m3_1khz (--period-us 1000, 32 000 cycles, instruction clock -icount shift=0,sleep=off with
# the image's delay-loop idle; worst cycle 0.15 ms of its 0.75 ms budget): the same scenario at
# 1 kHz, about 70-110 s. Enabled since the idle spins in chunks sized from its measured rate
# (SpinPacer, 2026-12-25): the idle loop had read the timer every 200 iterations, each read an
# MMIO access under QEMU's global lock, and that kept QEMU's main loop (the UART's bytes) from
# the lock on an idle host (0 of 3) and under load (1 of 2 beside two CPU hogs). With the
# chunks: see docs/fixed_point.md, "The M3 HIL on the instruction clock" (runs alone and beside
# helper builds at load 1.4-5; beside two CPU hogs and two builds, load 6.3, 1 of 2: the host
# tool starved, features skipped by its flow control and the target jumping after the gaps).
if(LIEACT_BOARD STREQUAL "qemu-mps2-an385" AND TARGET lieact_controller)
  set(LIEACT_HOST_TOOLS_DIR "${PROJECT_SOURCE_DIR}/build/host/host" CACHE PATH
      "Directory of the host preset's tools (lieact_hil drives the board image)")
  set(_m3_uart ${LIEACT_HOST_TOOLS_DIR}/lieact_hil --board m4f --qemu-run ${CMAKE_CURRENT_SOURCE_DIR}/qemu-run-an385.sh
      --image $<TARGET_FILE:lieact_controller> --insecure-v1)
  set(_m3_hil ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${_m3_uart} --m4f-clock instructions)
  add_test(NAME hil_m3 COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${_m3_uart} --report ${CMAKE_BINARY_DIR}/reports/hil-m3)
  set_tests_properties(hil_m3 PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
  add_test(NAME hil_m3_loaded COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-loaded.sh 1 ${_m3_uart})
  set_tests_properties(hil_m3_loaded PROPERTIES TIMEOUT 1500 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS under load")
  # The same over UDP (link=udp, as hil_m4f_udp; docs/hil.md, "The UDP link"), idle (about
  # 30 s) and beside two CPU hogs (1 run; 90-250 s at a load average of 10-15).
  # hil_m3_udp_loaded: 20 of 21 loaded runs passed (one counted the 40 mm jump as lag, a check
  # fixed in lieact_hil after it; 11 of 11 in a row since, 23-130 s each): enabled.
  set(LIEACT_HIL_UDP_SHIFT 2 CACHE STRING "lieact_hil --icount-shift of the UDP HIL tests (docs/hil.md)")
  set(_m3_udp ${LIEACT_HOST_TOOLS_DIR}/lieact_hil --board m4f --qemu-run ${CMAKE_CURRENT_SOURCE_DIR}/qemu-run-an385.sh
      --image $<TARGET_FILE:lieact_controller> --insecure-v1 --link udp --m4f-clock instructions
      --icount-shift ${LIEACT_HIL_UDP_SHIFT})
  add_test(NAME hil_m3_udp COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-hil.sh ${_m3_udp} --report ${CMAKE_BINARY_DIR}/reports/hil-m3-udp)
  set_tests_properties(hil_m3_udp PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
  add_test(NAME hil_m3_udp_loaded COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-loaded.sh 1 ${_m3_udp})
  set_tests_properties(hil_m3_udp_loaded PROPERTIES TIMEOUT 1500 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS under load")
  add_test(NAME hil_m3_1khz COMMAND ${_m3_hil} --period-us 1000 --report ${CMAKE_BINARY_DIR}/reports/hil-m3-1khz)
  set_tests_properties(hil_m3_1khz PROPERTIES TIMEOUT 900 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "lieact_hil: PASS")
endif()

# The M3 production MXT image (lieact_controller_mxt: fixed-point task, MXT backend on fixed
# point, no simulator; docs/mxt.md, "The Cortex-M3 production image") against lieact_mxt_sim in
# the network namespace tests/hil/run-mxt-m4f.sh creates, QEMU mps2-an385 with its LAN9118
# (qemu-run-an385.sh swaps the machine): the stream of hil_m4f_mxt_production over wire v2 under
# hil_key_m3's key, the same checks (docs/hil.md). About 12 s; skipped, with the reason printed,
# where network namespaces cannot be created.
if(LIEACT_BOARD STREQUAL "qemu-mps2-an385" AND TARGET lieact_controller_mxt)
  set(_m3_key ${CMAKE_BINARY_DIR}/tests/hil/m3.key)
  add_test(NAME hil_key_m3
    COMMAND sh -c "rm -f '${_m3_key}' '${_m3_key}.boot' && '${LIEACT_HOST_TOOLS_DIR}/lieact_keygen' '${_m3_key}' 0x4c410006")
  set_tests_properties(hil_key_m3 PROPERTIES FIXTURES_SETUP hil_key_m3)
  add_test(NAME hil_m3_mxt_production
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-mxt-m4f.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_mxt_sim ${CMAKE_CURRENT_SOURCE_DIR}/qemu-run-an385.sh
            $<TARGET_FILE:lieact_controller_mxt> ${CMAKE_BINARY_DIR}/reports/hil-m3-mxt-production 1400 stream)
  set_tests_properties(hil_m3_mxt_production PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: PASS" FIXTURES_REQUIRED hil_key_m3 LABELS mxt
                       ENVIRONMENT "LIEACT_MXT_M4F_ARGS=overrun_stop=1000000;LIEACT_MXT_STREAM=${LIEACT_HOST_TOOLS_DIR}/lieact_stream;LIEACT_MXT_KEY=${_m3_key}")
  # XYZ moves (robot=...:xyz): the poses of the fixed-point chain as binary32 words; the checks
  # of hil_m4f_mxt_production_xyz (every move XYZ, the simulator's joints of them inside the
  # range and the step, the encoders within 20 mrad). About 12 s.
  add_test(NAME hil_m3_mxt_production_xyz
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run-mxt-m4f.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_mxt_sim ${CMAKE_CURRENT_SOURCE_DIR}/qemu-run-an385.sh
            $<TARGET_FILE:lieact_controller_mxt> ${CMAKE_BINARY_DIR}/reports/hil-m3-mxt-production-xyz 1400 stream)
  set_tests_properties(hil_m3_mxt_production_xyz PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: XYZ moves: .*run-mxt-m4f: PASS" FIXTURES_REQUIRED hil_key_m3 LABELS mxt
                       ENVIRONMENT "LIEACT_MXT_MODE=xyz;LIEACT_MXT_M4F_ARGS=overrun_stop=1000000;LIEACT_MXT_STREAM=${LIEACT_HOST_TOOLS_DIR}/lieact_stream;LIEACT_MXT_KEY=${_m3_key}")
endif()

# End to end without a camera over Cyclone DDS (docs/transport.md): recorded features ->
# lieact_assoc --dds -> DDS (a loopback-only domain of this build) -> lieact_bridge -> lieact_controller ->
# simulated arm; the flange must follow the closed form within 1 mm. About 8 s.
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_bridge AND TARGET lieact_controller)
  find_package(Python3 COMPONENTS Interpreter)
  if(Python3_FOUND)
    add_test(NAME hil_assoc_dds
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/assoc_dds_e2e.py $<TARGET_FILE:lieact_assoc>
              $<TARGET_FILE:lieact_bridge> $<TARGET_FILE:lieact_controller>
              ${PROJECT_SOURCE_DIR}/tests/unit/host/data/assoc/visual_target.cfg ${CMAKE_CURRENT_BINARY_DIR}/assoc_dds ${LIEACT_DDS_DOMAIN_0})
    set_tests_properties(hil_assoc_dds PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  endif()
endif()

# DDS Security (identities, governance and permissions made by host/transport/make-security.sh
# at test time): the same end-to-end run with the association's and the controller side's
# identities, the controller subscribing to DDS itself (lieact_controller --dds, no bridge
# process; about 10 s), and who may publish or read what, an intruder, an untrusted CA and an
# unsecured participant refused, the controller counting none of theirs (about 15 s).
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_bridge AND TARGET lieact_controller AND Python3_FOUND)
  find_program(LIEACT_OPENSSL openssl)
  if(LIEACT_OPENSSL AND LIEACT_DDS_SECURITY_DIR)
    add_test(NAME hil_assoc_dds_secure
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/assoc_dds_e2e.py $<TARGET_FILE:lieact_assoc>
              $<TARGET_FILE:lieact_bridge> $<TARGET_FILE:lieact_controller>
              ${PROJECT_SOURCE_DIR}/tests/unit/host/data/assoc/visual_target.cfg ${CMAKE_CURRENT_BINARY_DIR}/assoc_dds_secure ${LIEACT_DDS_DOMAIN_1}
              --secure ${PROJECT_SOURCE_DIR}/host/transport/make-security.sh --direct)
    set_tests_properties(hil_assoc_dds_secure PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
    add_test(NAME dds_security
      COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/dds_security.py $<TARGET_FILE:lieact_dds_bench>
              ${PROJECT_SOURCE_DIR}/host/transport/make-security.sh ${CMAKE_CURRENT_BINARY_DIR}/dds_security ${LIEACT_DDS_DOMAIN_2}
              $<TARGET_FILE:lieact_controller>)
    set_tests_properties(dds_security PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
  else()
    message(STATUS "lieact tests: openssl or the DDS Security plugins missing; DDS Security tests skipped")
  endif()
endif()

# A lost publisher is noticed: the controller's DDS input sends a Stop when the activation
# writer's liveliness lapses (SIGKILL, no goodbye). About 5 s.
if(LIEACT_BOARD STREQUAL "host" AND TARGET lieact_dds_bench AND TARGET lieact_controller AND Python3_FOUND)
  add_test(NAME dds_liveliness
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/dds_liveliness.py $<TARGET_FILE:lieact_controller>
            $<TARGET_FILE:lieact_dds_bench> ${LIEACT_DDS_DOMAIN_6})
  set_tests_properties(dds_liveliness PROPERTIES TIMEOUT 60 RUN_SERIAL TRUE PASS_REGULAR_EXPRESSION "dds liveliness: PASS")
endif()

# CAN HIL: the CANopen master (lieact_gripper_hil) and lieact_gripper_sim in an x86-64 Linux VM
# under QEMU, on vcan0 and on two emulated SJA1000 controllers on one bus, candump logging
# every frame, and the control task driving the gripper (tests/hil/can_vm/run.sh,
# docs/gripper.md). About 20 s wall time; the Debian
# kernel / can-utils / busybox-static packages are fetched once into the build tree.
if(LIEACT_HOST_NATIVE AND TARGET lieact_gripper_sim AND TARGET lieact_gripper_hil)
  add_test(NAME hil_can_vm
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/can_vm/run.sh ${CMAKE_BINARY_DIR} ${CMAKE_BINARY_DIR}/can-vm-cache)
  set_tests_properties(hil_can_vm PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
    PASS_REGULAR_EXPRESSION "CAN HIL result 0" LABELS hil)
endif()

# The M4F images driving the simulator over their emulated LAN9118 + lwIP, in a network
# namespace the test creates (tests/hil/run-mxt-m4f.sh; skipped, with the reason printed, where
# network namespaces cannot be created). The simulator and lieact_stream come from the host
# preset's build. QEMU runs on the host clock here (the simulator keeps real time, so -icount
# cannot be used), and the late-cycle stop is raised (overrun_stop=1000000): on the shared CI
# host a descheduled QEMU makes cycles late (docs/hil.md, "MXT runs on the M4F").
if(LIEACT_BOARD STREQUAL "qemu-mps2-an386" AND TARGET lieact_controller_mxt_test)
  set(LIEACT_HOST_TOOLS_DIR "${PROJECT_SOURCE_DIR}/build/host/host" CACHE PATH
      "Directory of the host preset's tools (lieact_hil drives the board image)")
  set(_m4f_mxt ${CMAKE_CURRENT_SOURCE_DIR}/run-mxt-m4f.sh ${LIEACT_HOST_TOOLS_DIR}/lieact_mxt_sim ${LIEACT_QEMU_RUN})
  set(_m4f_env "LIEACT_MXT_M4F_ARGS=overrun_stop=1000000")
  # The production image (no simulator inside): lieact_stream's scenario on UART0 over wire v2
  # under hil_key_m4f's key (the image's own boot counter beside it), about 12 s.
  add_test(NAME hil_m4f_mxt_production
    COMMAND ${_m4f_mxt} $<TARGET_FILE:lieact_controller_mxt> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt-production 1400 stream)
  set_tests_properties(hil_m4f_mxt_production PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: PASS" FIXTURES_REQUIRED hil_key_m4f
                       ENVIRONMENT "${_m4f_env};LIEACT_MXT_STREAM=${LIEACT_HOST_TOOLS_DIR}/lieact_stream;LIEACT_MXT_KEY=${_m4f_key}")
  # The HIL image (self-fed circle, limit monitor): the run, then the fault runs of the Linux
  # controller (tests/hil/CMakeLists.txt above), 500 cycles (3.6 s) each, about 7 s of wall
  # time per run with QEMU's start and the ping: name, expected end, simulator fault options.
  add_test(NAME hil_m4f_mxt
    COMMAND ${_m4f_mxt} $<TARGET_FILE:lieact_controller_mxt_test> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt 700)
  set_tests_properties(hil_m4f_mxt PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: PASS" ENVIRONMENT "${_m4f_env}")
  set(_m4f_faults
    "drop_1pct|continue|--drop,0.01"
    "drop_10pct|drops|--drop,0.10"
    "drop_burst_2|continue|--drop-burst,2@300"
    "drop_burst_4|lost|--drop-burst,4@300"
    "delay_1_cycle|continue|--delay-cycles,1"
    "delay_3_cycles|lost|--delay-cycles,3"
    "late_25ms|lost|--late-us,25000"
    "duplicate|continue|--duplicate,0.2"
    "reorder|continue|--reorder,0.1"
    "corrupt|continue|--corrupt,0.05"
    "killed|killed|--exit-after,300"
    "silent|lost|--silent-after,300"
    "refused|refused|--speed-scale,0.02")
  foreach(_f ${_m4f_faults})
    string(REPLACE "|" ";" _parts "${_f}")
    list(GET _parts 0 _name)
    list(GET _parts 1 _expect)
    list(GET _parts 2 _opts)
    string(REPLACE "," ";" _opts "${_opts}")
    add_test(NAME hil_m4f_mxt_${_name}
      COMMAND ${_m4f_mxt} $<TARGET_FILE:lieact_controller_mxt_test> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt-${_name} 500 ${_expect} ${_opts})
    set_tests_properties(hil_m4f_mxt_${_name} PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS mxt
                         PASS_REGULAR_EXPRESSION "run-mxt-m4f: PASS" ENVIRONMENT "${_m4f_env}")
  endforeach()
  # The timing report's M4F MXT cycle (docs/timing.md, part 5): lieact_timing runs the HIL image
  # for 280 cycles (2 s) against lieact_mxt_sim in the namespace run-mxt-m4f.sh creates, beside a
  # 10-cycle Linux control run (the report's part 1, which it always has). Checks that both
  # figures come out: the simulator's log has an interval for nearly every pair of moves (at
  # least 250) and the board timed round trips; the values are not checked (QEMU without
  # -icount follows the shared host's clock). Skipped, with the tool's reason, where network
  # namespaces cannot be made. About 6 s.
  set(_timing_m4f ${CMAKE_BINARY_DIR}/reports/timing-mxt-m4f)
  add_test(NAME timing_report_mxt_m4f
    COMMAND sh -c "rm -rf '${_timing_m4f}' && '${LIEACT_HOST_TOOLS_DIR}/lieact_timing' --period-us 1000 --cycles 10 --no-cyclictest --qemu-run '${LIEACT_QEMU_RUN}' --mxt-sim '${LIEACT_HOST_TOOLS_DIR}/lieact_mxt_sim' --mxt-m4f-image '$<TARGET_FILE:lieact_controller_mxt_test>' --mxt-m4f-script '${CMAKE_CURRENT_SOURCE_DIR}/run-mxt-m4f.sh' --mxt-m4f-cycles 280 --out '${_timing_m4f}' && grep -q '^## The MXT cycle on the Cortex-M4F' '${_timing_m4f}/timing.md'")
  set_tests_properties(timing_report_mxt_m4f PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE LABELS mxt
                       PASS_REGULAR_EXPRESSION "mxt m4f: period error n (2[5-9][0-9]|[3-9][0-9][0-9]) .* round trip n [1-9]"
                       SKIP_REGULAR_EXPRESSION "mxt m4f: skipped")
  # XYZ moves (robot=<ip>:<port>:xyz, docs/mxt.md), as the Linux controller's XYZ set: the HIL
  # image's run (about 6 s) and one fault run that continues (about 5 s), the production image's
  # stream (about 12 s); the simulator must have logged XYZ moves only, its joints of them inside
  # the range, within the step limit and followed by the encoders.
  add_test(NAME hil_m4f_mxt_xyz
    COMMAND ${_m4f_mxt} $<TARGET_FILE:lieact_controller_mxt_test> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt-xyz 700)
  set_tests_properties(hil_m4f_mxt_xyz PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS mxt
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: XYZ moves: .*run-mxt-m4f: PASS" ENVIRONMENT "${_m4f_env};LIEACT_MXT_MODE=xyz")
  add_test(NAME hil_m4f_mxt_xyz_drop_1pct
    COMMAND ${_m4f_mxt} $<TARGET_FILE:lieact_controller_mxt_test> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt-xyz-drop_1pct 500 continue --drop 0.01)
  set_tests_properties(hil_m4f_mxt_xyz_drop_1pct PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE SKIP_RETURN_CODE 77 LABELS mxt
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: XYZ moves: .*run-mxt-m4f: PASS" ENVIRONMENT "${_m4f_env};LIEACT_MXT_MODE=xyz")
  add_test(NAME hil_m4f_mxt_production_xyz
    COMMAND ${_m4f_mxt} $<TARGET_FILE:lieact_controller_mxt> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt-production-xyz 1400 stream)
  set_tests_properties(hil_m4f_mxt_production_xyz PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: XYZ moves: .*run-mxt-m4f: PASS" FIXTURES_REQUIRED hil_key_m4f
                       ENVIRONMENT "${_m4f_env};LIEACT_MXT_MODE=xyz;LIEACT_MXT_STREAM=${LIEACT_HOST_TOOLS_DIR}/lieact_stream;LIEACT_MXT_KEY=${_m4f_key}")
  # The production run under a ping flood (lwIP's MXT profile: 3 pool buffers, MEMP_NUM_PBUF 1,
  # a 3-frame LAN9118 ring): 2000 echo requests at flood rate (ping -f, root in the test's
  # namespace; at most 8 s) while the stream runs; every check of the production run holds and
  # the board answers part of the flood (docs/mxt.md).
  add_test(NAME hil_m4f_mxt_production_ping_flood
    COMMAND ${_m4f_mxt} $<TARGET_FILE:lieact_controller_mxt> ${CMAKE_BINARY_DIR}/reports/hil-m4f-mxt-production-ping-flood 1400 stream)
  set_tests_properties(hil_m4f_mxt_production_ping_flood PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE SKIP_RETURN_CODE 77
                       PASS_REGULAR_EXPRESSION "run-mxt-m4f: ping flood: .*run-mxt-m4f: PASS" FIXTURES_REQUIRED hil_key_m4f
                       ENVIRONMENT "${_m4f_env};LIEACT_MXT_PING_FLOOD=-f -c 2000 -w 8;LIEACT_MXT_STREAM=${LIEACT_HOST_TOOLS_DIR}/lieact_stream;LIEACT_MXT_KEY=${_m4f_key}")
  # A robot= that is not <ip>[:<port>][:joint|:xyz] as a whole ends both images with exit 64 and
  # one line naming it, before any device starts (no network needed; under a second each).
  foreach(_img lieact_controller_mxt_test lieact_controller_mxt)
    foreach(_case "mode_xy|10.0.0.1:10000:xy" "after_mode|10.0.0.1:10000:xyz:joint" "port_10000x|10.0.0.1:10000x"
                  "address_256|10.0.0.256:10000")
      string(REPLACE "|" ";" _parts "${_case}")
      list(GET _parts 0 _id)
      list(GET _parts 1 _bad)
      add_test(NAME ${_img}_refuses_robot_${_id}
        COMMAND ${CMAKE_COMMAND} -DRUN=${LIEACT_QEMU_RUN} -DMACHINE=${LIEACT_QEMU_MACHINE} -DIMAGE=$<TARGET_FILE:${_img}>
                "-DWORDS=cycles=5 robot=${_bad}" -DWORD=robot=${_bad} "-DEXPECT=^controller: robot=${_bad}: not <a.b.c.d>" -DSTATUS=64
                -P ${PROJECT_SOURCE_DIR}/tests/target/refuses_word.cmake)
      set_tests_properties(${_img}_refuses_robot_${_id} PROPERTIES TIMEOUT 60 LABELS mxt)
    endforeach()
  endforeach()
endif()
