#pragma once
/// The text of a wire v2 key file (docs/wire.md, "Key provisioning"), parsed without
/// allocation: the one parser of the format, used by the host tools (host/session_key.hpp) and
/// by boards that read their key at boot (the M4F controller over semihosting).
///
/// Format: lines of `<name> <value>`; '#' starts a comment; blank lines ignored.
///   key_id <u32, decimal or 0x hex>
///   key    <32..128 hex digits: 16..64 bytes>
/// Each name exactly once; anything else is refused with the line number and a reason.
#include <cstddef>
#include <cstdint>

#include <lieact/wire/session.hpp>

namespace lieact::wire {

struct KeyText {
  std::uint32_t key_id = 0;
  std::uint8_t bytes[kMaxKeySize] = {};
  std::size_t size = 0;
};

/// ok, or the reason and the 1-based line it concerns (0: the file as a whole).
struct KeyTextResult {
  const char* error = nullptr;
  int line = 0;
  bool ok() const noexcept { return error == nullptr; }
};

namespace key_text_detail {

inline int hex_digit(char c) noexcept {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

inline bool space(char c) noexcept { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

inline bool same(const char* a, std::size_t n, const char* word) noexcept {
  std::size_t i = 0;
  for (; i < n; ++i)
    if (word[i] == '\0' || word[i] != a[i]) return false;
  return word[i] == '\0';
}

inline bool parse_u32(const char* s, std::size_t n, std::uint32_t& v) noexcept {
  if (n == 0) return false;
  std::uint64_t acc = 0;
  std::size_t i = 0;
  int base = 10;
  if (n > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    i = 2;
  }
  for (; i < n; ++i) {
    const int d = hex_digit(s[i]);
    if (d < 0 || d >= base) return false;
    acc = acc * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(d);
    if (acc > 0xFFFFFFFFull) return false;
  }
  v = static_cast<std::uint32_t>(acc);
  return true;
}

}  // namespace key_text_detail

/// Parses n bytes of key-file text into out (written only on success).
[[nodiscard]] inline KeyTextResult parse_key_text(const char* text, std::size_t n, KeyText& out) noexcept {
  using namespace key_text_detail;
  KeyText k;
  bool have_id = false, have_key = false;
  int line = 0;
  std::size_t pos = 0;
  while (pos < n) {
    ++line;
    std::size_t end = pos;
    while (end < n && text[end] != '\n') ++end;
    std::size_t stop = pos;
    while (stop < end && text[stop] != '#') ++stop;
    // Up to three words: name, value, and one too many.
    const char* w[3] = {};
    std::size_t wn[3] = {};
    int words = 0;
    for (std::size_t i = pos; i < stop && words < 3;) {
      while (i < stop && space(text[i])) ++i;
      if (i >= stop) break;
      const std::size_t b = i;
      while (i < stop && !space(text[i])) ++i;
      w[words] = text + b;
      wn[words] = i - b;
      ++words;
    }
    pos = end + 1;
    if (words == 0) continue;
    if (words != 2) return {"expected '<name> <value>'", line};
    if (same(w[0], wn[0], "key_id")) {
      if (have_id) return {"key_id given twice", line};
      if (!parse_u32(w[1], wn[1], k.key_id)) return {"key_id is not a 32-bit number", line};
      have_id = true;
    } else if (same(w[0], wn[0], "key")) {
      if (have_key) return {"key given twice", line};
      if (wn[1] % 2 != 0 || wn[1] < 2 * kMinKeySize || wn[1] > 2 * kMaxKeySize)
        return {"key must be 32..128 hex digits (16..64 bytes)", line};
      for (std::size_t i = 0; i < wn[1]; i += 2) {
        const int hi = hex_digit(w[1][i]), lo = hex_digit(w[1][i + 1]);
        if (hi < 0 || lo < 0) return {"key is not hexadecimal", line};
        k.bytes[i / 2] = static_cast<std::uint8_t>(hi * 16 + lo);
      }
      k.size = wn[1] / 2;
      have_key = true;
    } else {
      return {"unknown name", line};
    }
  }
  if (!have_id) return {"no key_id line", 0};
  if (!have_key) return {"no key line", 0};
  out = k;
  for (std::uint8_t& b : k.bytes) b = 0;
  return {};
}

}  // namespace lieact::wire
