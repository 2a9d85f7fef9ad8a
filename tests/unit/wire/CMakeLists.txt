# Activation layer and wire format (firmware/include/lieact/activation, .../wire).
# test_activation_unit and test_wire_unit run on the host and every board; the thread races
# of the SPSC queue and the 64-bit clock need threads and run on the host only.
lieact_add_suite(test_wire_unit SMOKE SOURCES wire_crc_cobs.cpp wire_frames.cpp wire_clock_sync.cpp TIMEOUT 300)
# Wire v2 authenticated session: host and boards (the M4F full set); needs lieact::mbedcrypto
# (Debian's libmbedcrypto on the host, the board library built from the fetched sources).
if(TARGET lieact::mbedcrypto)
  lieact_add_suite(test_wire_session SOURCES wire_session.cpp LIBS lieact::mbedcrypto TIMEOUT 300)
  if(TARGET test_wire_session)
    # The board provisioning path, with the committed test-only key.
    lieact_wire_key(test_wire_session ${PROJECT_SOURCE_DIR}/tests/unit/data/wire_test.key)
  endif()
  if(TARGET test_wire_session AND LIEACT_HOST_NATIVE)
    target_compile_definitions(test_wire_session PRIVATE LIEACT_SESSION_MD_REFERENCE=1)
  endif()
endif()
