# Host tools' libraries (reports). Host builds only.
if(TARGET lieact_host_report)
  lieact_add_suite(test_host_report HOST_ONLY SOURCES host_report.cpp LIBS lieact_host_report TIMEOUT 60)
endif()
