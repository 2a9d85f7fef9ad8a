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
# lieact::lwip: the general pool sizes (port/lwipopts.h); lieact::lwip_mxt: the production MXT
# image's, sized from its traffic and built for size (-Os).
foreach(_v lwip lwip_mxt)
  add_library(lieact_${_v} STATIC EXCLUDE_FROM_ALL ${_lwip_c} src/lwip_stack.cpp)
  add_library(lieact::${_v} ALIAS lieact_${_v})
  target_include_directories(lieact_${_v} SYSTEM PUBLIC ${_l}/include ${CMAKE_CURRENT_SOURCE_DIR}/port)
  target_include_directories(lieact_${_v} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(lieact_${_v} PUBLIC lieact::hal)
endforeach()
target_compile_definitions(lieact_lwip_mxt PUBLIC LIEACT_LWIP_PROFILE_MXT)
# Link-time optimised with the image (fat objects: the archive's index stays the plain one),
# without the mod/ref analysis GCC 12.2 gets wrong at the link (docs/mxt.md, "Link-time
# optimisation and -fno-ipa-modref"; the option is kept per function into the link).
target_compile_options(lieact_lwip_mxt PRIVATE -Os -flto -ffat-lto-objects -fno-ipa-modref)
