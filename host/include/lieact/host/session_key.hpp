#pragma once
/// The host side of wire v2 key provisioning (docs/wire.md, "Key provisioning"): the key file
/// a host tool reads, the same file a board build embeds (LIEACT_WIRE_KEY_FILE), and a
/// generator for new keys from the operating system's random source.
///
/// File format (text; '#' starts a comment; blank lines ignored):
///   key_id <u32, decimal or 0x hex>
///   key    <32..128 hex digits: 16..64 bytes; 32 bytes advised>
/// The file must not be readable or writable by group or others (mode 0600, as ssh demands
/// of its private keys): a key everyone on the machine can read authenticates no one.
#include <cstdint>
#include <string>

#include <lieact/wire/session.hpp>

namespace lieact::host {

struct SessionKey {
  std::uint32_t key_id = 0;
  std::uint8_t bytes[wire::kMaxKeySize] = {};
  std::size_t size = 0;
};

/// Parses the text of a key file; false and a reason (with the line number) on error.
bool parse_session_key(const std::string& text, SessionKey& out, std::string& error);

/// Reads and parses path; refuses a file that group or others may read or write.
bool load_session_key(const std::string& path, SessionKey& out, std::string& error);

/// Writes a new key file (mode 0600, refuses to overwrite) with `size` random bytes from
/// getrandom(2).
bool write_new_session_key(const std::string& path, std::uint32_t key_id, std::size_t size, std::string& error);

}  // namespace lieact::host
