# Activation layer and wire format (firmware/include/lieact/activation, .../wire).
# test_activation_unit and test_wire_unit run on the host and every board; the thread races
# of the SPSC queue and the 64-bit clock need threads and run on the host only.
lieact_add_suite(test_activation_unit SOURCES activation_feature.cpp activation_buffers.cpp TIMEOUT 300)
if(LIEACT_HOST_NATIVE)
  find_package(Threads REQUIRED)
  lieact_add_suite(test_activation_race HOST_ONLY SOURCES activation_race.cpp LIBS Threads::Threads TIMEOUT 120)
endif()
