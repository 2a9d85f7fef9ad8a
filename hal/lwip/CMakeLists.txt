# lieact::lwip — lwIP 2.1 (NO_SYS, IPv4 + ARP + ICMP + UDP, static pools) for the Cortex-M
# boards, from Debian's lwip source package fetched by host/tools/fetch-sources.sh into
# build/_sources/lwip (never committed), with lieact's options (port/lwipopts.h), and the HAL
# glue: a netif over any Ethernet frame device, a DatagramSocket over a udp_pcb. Built only when
# a target links it.
if(NOT LIEACT_CORTEX_M)
  return()
endif()
set(LIEACT_LWIP_SOURCE_DIR "${PROJECT_SOURCE_DIR}/build/_sources/lwip" CACHE PATH
    "Unpacked Debian lwip source package (host/tools/fetch-sources.sh)")
if(NOT EXISTS ${LIEACT_LWIP_SOURCE_DIR}/src/core/udp.c)
  execute_process(COMMAND ${PROJECT_SOURCE_DIR}/host/tools/fetch-sources.sh ${PROJECT_SOURCE_DIR} RESULT_VARIABLE _fetch_rc)
endif()
if(NOT EXISTS ${LIEACT_LWIP_SOURCE_DIR}/src/core/udp.c)
  message(STATUS "lieact: lwip sources not in ${LIEACT_LWIP_SOURCE_DIR} (host/tools/fetch-sources.sh); lieact::lwip skipped")
  return()
endif()
set(_l ${LIEACT_LWIP_SOURCE_DIR}/src)
set(_lwip_c
  ${_l}/core/init.c ${_l}/core/def.c ${_l}/core/inet_chksum.c ${_l}/core/ip.c ${_l}/core/mem.c
  ${_l}/core/memp.c ${_l}/core/netif.c ${_l}/core/pbuf.c ${_l}/core/udp.c ${_l}/core/timeouts.c
  ${_l}/core/ipv4/etharp.c ${_l}/core/ipv4/icmp.c ${_l}/core/ipv4/ip4.c ${_l}/core/ipv4/ip4_addr.c
  ${_l}/netif/ethernet.c)
# Third-party C: its own warning level; lieact's glue (C++) with the strict set.
set_source_files_properties(${_lwip_c} PROPERTIES COMPILE_OPTIONS "-Wall;-Wno-address;-Werror")
set_source_files_properties(src/lwip_stack.cpp PROPERTIES COMPILE_OPTIONS
  "-Wall;-Wextra;-Wshadow;-Wconversion;-Wsign-conversion;-Wdouble-promotion;-Werror")
# lieact::lwip: the board tests and the controller image's link=udp (full-size frames); the
# production MXT images run the smaller hal/ipv4 stack instead (docs/mxt.md).
add_library(lieact_lwip STATIC EXCLUDE_FROM_ALL ${_lwip_c} src/lwip_stack.cpp)
add_library(lieact::lwip ALIAS lieact_lwip)
target_include_directories(lieact_lwip SYSTEM PUBLIC ${_l}/include ${CMAKE_CURRENT_SOURCE_DIR}/port)
target_include_directories(lieact_lwip PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(lieact_lwip PUBLIC lieact::hal)
