/* mbedTLS configuration of the lieact board images (MBEDTLS_CONFIG_FILE): only what the wire
 * v2 session needs (SHA-256 for HMAC-SHA256, wire/hmac_sha256.hpp), nothing that reads a clock,
 * a file or an entropy source, and no dynamic memory: the platform layer's calloc/free are
 * mapped to symbols that exist nowhere, so any module that would allocate fails to link
 * (in addition to the board images' no_heap guard). */
#ifndef LIEACT_MBEDTLS_CONFIG_H
#define LIEACT_MBEDTLS_CONFIG_H

#define MBEDTLS_SHA256_C
/* MBEDTLS_SHA256_SMALLER (rolled loop) saves 1.5 KB of flash (1.6 KB instead of 3.1 KB) for
 * about 25 % more instructions per frame (docs/wire.md): set only in lieact::mbedcrypto_small,
 * the size-bound production MXT image's build (docs/mxt.md, "Production image"). */
#if defined(LIEACT_MBEDTLS_SHA256_SMALLER)
#define MBEDTLS_SHA256_SMALLER
#endif

#define MBEDTLS_PLATFORM_C
#define MBEDTLS_PLATFORM_MEMORY
#define MBEDTLS_PLATFORM_NO_STD_FUNCTIONS
#define MBEDTLS_PLATFORM_CALLOC_MACRO lieact_mbedtls_calloc_is_not_available
#define MBEDTLS_PLATFORM_FREE_MACRO lieact_mbedtls_free_is_not_available

#include "mbedtls/check_config.h"

#endif
