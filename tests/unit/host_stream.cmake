# Host streaming library (host/include/lieact/host/stream): host only.
if(TARGET lieact_host_stream)
  find_package(Threads REQUIRED)
  lieact_add_suite(test_host_stream HOST_ONLY SOURCES host_stream.cpp LIBS lieact::host_stream Threads::Threads TIMEOUT 120)
endif()
