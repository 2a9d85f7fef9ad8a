# Activation layer and wire format (firmware/include/lieact/activation, .../wire).
# test_activation_unit and test_wire_unit run on the host and every board; the thread races
# of the SPSC queue and the 64-bit clock need threads and run on the host only.
lieact_add_suite(test_activation_unit SOURCES activation_feature.cpp activation_buffers.cpp TIMEOUT 300)
lieact_add_suite(test_wire_unit SMOKE SOURCES wire_crc_cobs.cpp wire_frames.cpp wire_clock_sync.cpp TIMEOUT 300)
if(LIEACT_HOST_NATIVE)
  find_package(Threads REQUIRED)
  lieact_add_suite(test_activation_race HOST_ONLY SOURCES activation_race.cpp LIBS Threads::Threads TIMEOUT 120)
endif()
# Wire v2 authenticated session: host and boards (the M4F full set); needs lieact::mbedcrypto
# (Debian's libmbedcrypto on the host, the board library built from the fetched sources).
if(TARGET lieact::mbedcrypto)
  lieact_add_suite(test_wire_session SOURCES wire_session.cpp LIBS lieact::mbedcrypto TIMEOUT 300)
  if(TARGET test_wire_session)
    # The board provisioning path, with the committed test-only key.
    lieact_wire_key(test_wire_session ${CMAKE_CURRENT_SOURCE_DIR}/data/wire_test.key)
  endif()
  # The unchanged v1 WireLink on an authenticated link (hal/session_port.hpp).
  lieact_add_suite(test_hal_session_port SOURCES hal_session_port.cpp LIBS lieact::hal_sim lieact::mbedcrypto TIMEOUT 120)
  if(TARGET test_wire_session AND LIEACT_HOST_NATIVE)
    target_compile_definitions(test_wire_session PRIVATE LIEACT_SESSION_MD_REFERENCE=1)
  endif()
endif()
if(TARGET lieact::host_session)
  lieact_add_suite(test_host_session_key HOST_ONLY SOURCES host_session_key.cpp LIBS lieact::host_session TIMEOUT 60)
  if(TARGET test_host_session_key)
    target_compile_definitions(test_host_session_key PRIVATE LIEACT_TEST_KEY_FILE="${CMAKE_CURRENT_SOURCE_DIR}/data/wire_test.key")
  endif()
endif()
if(TARGET lieact::host_secure_link AND TARGET lieact_hal_posix)
  lieact_add_suite(test_host_secure_link HOST_ONLY SOURCES host_secure_link.cpp
    LIBS lieact::host_secure_link lieact::hal_posix lieact::hal_sim TIMEOUT 60)
  if(TARGET test_host_secure_link)
    target_compile_definitions(test_host_secure_link PRIVATE LIEACT_TEST_KEY_FILE="${CMAKE_CURRENT_SOURCE_DIR}/data/wire_test.key")
  endif()
endif()
