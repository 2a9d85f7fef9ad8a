# lieact::mbedcrypto — the audited primitives under the wire v2 MAC (wire/hmac_sha256.hpp).
# Host builds link Debian's libmbedcrypto (libmbedtls-dev). Every other build compiles the
# few needed modules from Debian's mbedtls source package, fetched by host/tools/fetch-sources.sh
# into build/_sources/mbedtls (never committed), with lieact_mbedtls_config.h: no allocation,
# no clock, no files. The board library is only built when a target links it.
if(LIEACT_BOARD STREQUAL "host")
  find_path(LIEACT_MBEDTLS_INCLUDE mbedtls/sha256.h)
  find_library(LIEACT_MBEDCRYPTO_LIB mbedcrypto)
  if(NOT LIEACT_MBEDTLS_INCLUDE OR NOT LIEACT_MBEDCRYPTO_LIB)
    message(STATUS "lieact: libmbedtls-dev not found (host/tools/install-deps.sh); wire v2 session skipped")
    return()
  endif()
  add_library(lieact_mbedcrypto INTERFACE)
  target_include_directories(lieact_mbedcrypto SYSTEM INTERFACE ${LIEACT_MBEDTLS_INCLUDE})
  target_link_libraries(lieact_mbedcrypto INTERFACE ${LIEACT_MBEDCRYPTO_LIB})
else()
  set(LIEACT_MBEDTLS_SOURCE_DIR "${PROJECT_SOURCE_DIR}/build/_sources/mbedtls" CACHE PATH
      "Unpacked Debian mbedtls source package (host/tools/fetch-sources.sh)")
  if(NOT EXISTS ${LIEACT_MBEDTLS_SOURCE_DIR}/library/sha256.c)
    execute_process(COMMAND ${PROJECT_SOURCE_DIR}/host/tools/fetch-sources.sh ${PROJECT_SOURCE_DIR}
                    RESULT_VARIABLE _fetch_rc)
  endif()
  if(NOT EXISTS ${LIEACT_MBEDTLS_SOURCE_DIR}/library/sha256.c)
    message(STATUS "lieact: mbedtls sources not in ${LIEACT_MBEDTLS_SOURCE_DIR} (host/tools/fetch-sources.sh); wire v2 session skipped")
    return()
  endif()
  add_library(lieact_mbedcrypto STATIC EXCLUDE_FROM_ALL
    ${LIEACT_MBEDTLS_SOURCE_DIR}/library/sha256.c
    ${LIEACT_MBEDTLS_SOURCE_DIR}/library/platform.c
    ${LIEACT_MBEDTLS_SOURCE_DIR}/library/platform_util.c)
  target_include_directories(lieact_mbedcrypto SYSTEM PUBLIC
    ${LIEACT_MBEDTLS_SOURCE_DIR}/include ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(lieact_mbedcrypto PUBLIC MBEDTLS_CONFIG_FILE="lieact_mbedtls_config.h")
  target_compile_options(lieact_mbedcrypto PRIVATE -Wall -Wextra -Werror)
endif()
add_library(lieact::mbedcrypto ALIAS lieact_mbedcrypto)
