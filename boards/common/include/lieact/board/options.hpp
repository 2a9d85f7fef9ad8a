#pragma once
/// The `key=value` words of a board image's command line (the semihosting command line on the
/// QEMU boards, the process arguments on Linux), read against a table of the words the image
/// takes: a small constexpr array of `Option` (name, unit, default, range, help, kind).
///
/// `Words<N>::parse` reads every word of the line and refuses what the table does not say: an
/// unknown key, a number that is not a whole decimal number or is out of its range, a key given
/// twice, `key=` without a value, a value on a flag. Nothing is ignored, so a typo in a word
/// cannot leave an option at its default unnoticed. No allocation, no exception, no printf:
/// the error is described into a caller's buffer (`describe_error`), and the board prints it
/// with board::write. On Linux the same table becomes CLI11 options (controller_linux.cpp).
#include <cstddef>
#include <cstdint>

namespace lieact::board::options {

enum class Kind : std::uint8_t {
  Number,  ///< key=<whole decimal number in [min, max]>
  Flag,    ///< key alone (no value)
  Text,    ///< key=<text, not empty, no space> (a path, an address: checked by its reader)
};

/// A word's help text: kept on Linux (CLI11's --help); the bare-metal images never print it, so
/// there it is an empty member that takes no room in their tables.
#ifdef LIEACT_BOARD_CPU_HZ
struct OptionHelp {
  constexpr OptionHelp(const char*) noexcept {}  // NOLINT(google-explicit-constructor): a text converts
};
#else
using OptionHelp = const char*;
#endif

/// One word of an image's command line.
struct Option {
  const char* name;  ///< the key, without '='
  const char* unit;  ///< "us", "ms", "cycles", ... ("" for flags and texts)
  std::uint32_t def;  ///< the default of a number (a flag: 0 = off)
  std::uint32_t min;
  std::uint32_t max;
  [[no_unique_address]] OptionHelp help;
  Kind kind;
};

/// A copy of `o` with another default (the same word in an image whose default differs).
constexpr Option with_default(Option o, std::uint32_t def) noexcept {
  o.def = def;
  return o;
}

enum class Error : std::uint8_t { None, UnknownKey, BadNumber, OutOfRange, Duplicate, EmptyValue, FlagWithValue };

namespace detail {

constexpr bool same(const char* a, std::size_t n, const char* b) noexcept {
  std::size_t i = 0;
  for (; i < n; ++i)
    if (b[i] == '\0' || a[i] != b[i]) return false;
  return b[n] == '\0';
}

/// Appends `text` (at most `n` characters, or up to its NUL) to `buf` at `k`; keeps the NUL.
inline void put(char* buf, std::size_t cap, std::size_t& k, const char* text, std::size_t n = static_cast<std::size_t>(-1)) noexcept {
  for (std::size_t i = 0; i < n && text[i] != '\0' && k + 1 < cap; ++i) buf[k++] = text[i];
  buf[k] = '\0';
}

inline void put_u32(char* buf, std::size_t cap, std::size_t& k, std::uint32_t v) noexcept {
  char t[11];
  std::size_t n = 0;
  do {
    t[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0);
  char r[11];
  for (std::size_t i = 0; i < n; ++i) r[i] = t[n - 1 - i];
  put(buf, cap, k, r, n);
}

}  // namespace detail

/// The values of the words of one command line, against the table `table` (N options).
template <std::size_t N>
class Words {
 public:
  constexpr explicit Words(const Option (&table)[N]) noexcept : table_(table) {
    for (std::size_t i = 0; i < N; ++i) value_[i] = table[i].def;
  }

  /// Reads the space-separated words of `cmd` (the program's name first when `skip_first`).
  /// Stops at the first bad word: the error, and the word in `bad_word()`. `cmd` must outlive
  /// the texts read from it (they point into it).
  Error parse(const char* cmd, bool skip_first) noexcept {
    const char* p = cmd;
    bool first = true;
    while (*p != '\0') {
      while (*p == ' ') ++p;
      if (*p == '\0') break;
      std::size_t n = 0;
      while (p[n] != '\0' && p[n] != ' ') ++n;
      if (!(first && skip_first)) {
        const Error e = parse_word(p, n);
        if (e != Error::None) return e;
      }
      first = false;
      p += n;
    }
    return Error::None;
  }

  /// Reads one word (`n` characters at `w`).
  Error parse_word(const char* w, std::size_t n) noexcept {
    bad_ = w;
    bad_n_ = n;
    std::size_t eq = 0;
    while (eq < n && w[eq] != '=') ++eq;
    const std::size_t i = find(w, eq);
    if (i == N) return error_ = Error::UnknownKey;
    error_option_ = i;
    if (given_[i]) return error_ = Error::Duplicate;
    const Option& o = table_[i];
    if (o.kind == Kind::Flag) {
      if (eq != n) return error_ = Error::FlagWithValue;
      value_[i] = 1;
    } else {
      if (eq == n || eq + 1 == n) return error_ = Error::EmptyValue;
      const char* v = w + eq + 1;
      const std::size_t vn = n - eq - 1;
      if (o.kind == Kind::Number) {
        std::uint64_t x = 0;  // saturates above 2^32: any run of digits is a number, maybe out of range
        for (std::size_t k = 0; k < vn; ++k) {
          if (v[k] < '0' || v[k] > '9') return error_ = Error::BadNumber;
          x = x * 10u + static_cast<std::uint64_t>(v[k] - '0');
          if (x > 0xFFFF'FFFFull) x = 0x1'0000'0000ull;
        }
        if (x < o.min || x > o.max) return error_ = Error::OutOfRange;
        value_[i] = static_cast<std::uint32_t>(x);
      } else {
        text_[i] = v;
        text_n_[i] = vn;
      }
    }
    given_[i] = true;
    bad_ = nullptr;
    bad_n_ = 0;
    return error_ = Error::None;
  }

  /// The value of a number (its default when not given), 1 / 0 for a flag. `name` must be in
  /// the table (else 0).
  std::uint32_t number(const char* name) const noexcept {
    const std::size_t i = index(name);
    return i == N ? 0u : value_[i];
  }
  bool flag(const char* name) const noexcept { return number(name) != 0; }
  bool given(const char* name) const noexcept {
    const std::size_t i = index(name);
    return i != N && given_[i];
  }
  /// A text's value copied into `out` (NUL-terminated); false when not given or too long.
  bool text(const char* name, char* out, std::size_t cap) const noexcept {
    const char* v = nullptr;
    std::size_t n = 0;
    if (!text_view(name, v, n) || n >= cap) return false;
    for (std::size_t k = 0; k < n; ++k) out[k] = v[k];
    out[n] = '\0';
    return true;
  }

  /// A text's value as given: `n` characters at `v` (into the command line, no NUL); false
  /// when not given.
  bool text_view(const char* name, const char*& v, std::size_t& n) const noexcept {
    const std::size_t i = index(name);
    if (i == N || !given_[i] || text_[i] == nullptr) return false;
    v = text_[i];
    n = text_n_[i];
    return true;
  }

  Error error() const noexcept { return error_; }

  /// One line (no newline) saying what is wrong with the bad word, e.g.
  /// "unknown word 'cylces=5'" or "cycles=abc: not a whole number (cycles=<cycles>, 1..100000)".
  /// Returns its length.
  std::size_t describe_error(char* buf, std::size_t cap) const noexcept {
    if (cap == 0) return 0;
    std::size_t k = 0;
    buf[0] = '\0';
    if (error_ == Error::None) return 0;
    if (error_ == Error::UnknownKey) {
      detail::put(buf, cap, k, "unknown word '");
      detail::put(buf, cap, k, bad_, bad_n_);
      detail::put(buf, cap, k, "'");
      return k;
    }
    const Option& o = table_[error_option_];
    detail::put(buf, cap, k, bad_, bad_n_);
    switch (error_) {
      case Error::BadNumber: detail::put(buf, cap, k, ": not a whole number"); break;
      case Error::OutOfRange: detail::put(buf, cap, k, ": out of range"); break;
      case Error::Duplicate: detail::put(buf, cap, k, ": given twice"); break;
      case Error::EmptyValue: detail::put(buf, cap, k, ": no value"); break;
      case Error::FlagWithValue: detail::put(buf, cap, k, ": takes no value"); break;
      default: break;
    }
    detail::put(buf, cap, k, " (");
    k = describe_option(o, buf, cap, k);
    detail::put(buf, cap, k, ")");
    return k;
  }

  /// Appends the usage of `o` at `k` ("cycles=<cycles> 1..100000, default 1400"); returns the
  /// new length.
  static std::size_t describe_option(const Option& o, char* buf, std::size_t cap, std::size_t k) noexcept {
    detail::put(buf, cap, k, o.name);
    if (o.kind == Kind::Flag) return k;
    detail::put(buf, cap, k, "=<");
    detail::put(buf, cap, k, o.kind == Kind::Number && o.unit[0] != '\0' ? o.unit : (o.kind == Kind::Number ? "n" : "text"));
    detail::put(buf, cap, k, ">");
    if (o.kind == Kind::Number) {
      detail::put(buf, cap, k, " ");
      detail::put_u32(buf, cap, k, o.min);
      detail::put(buf, cap, k, "..");
      detail::put_u32(buf, cap, k, o.max);
      detail::put(buf, cap, k, ", default ");
      detail::put_u32(buf, cap, k, o.def);
    }
    return k;
  }

  static constexpr std::size_t size() noexcept { return N; }
  const Option& option(std::size_t i) const noexcept { return table_[i]; }

 private:
  std::size_t find(const char* w, std::size_t n) const noexcept {
    for (std::size_t i = 0; i < N; ++i)
      if (detail::same(w, n, table_[i].name)) return i;
    return N;
  }
  std::size_t index(const char* name) const noexcept {
    std::size_t n = 0;
    while (name[n] != '\0') ++n;
    return find(name, n);
  }

  const Option (&table_)[N];
  std::uint32_t value_[N]{};
  bool given_[N]{};
  const char* text_[N]{};
  std::size_t text_n_[N]{};
  Error error_ = Error::None;
  std::size_t error_option_ = 0;
  const char* bad_ = nullptr;
  std::size_t bad_n_ = 0;
};

}  // namespace lieact::board::options
