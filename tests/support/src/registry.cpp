// The test registry shared by both runners: cases in registration order, seed and scale.
#include "registry.hpp"

namespace lieact::test {
namespace {
Case* g_head = nullptr;
Case* g_tail = nullptr;
WordTable* g_words = nullptr;
WordTable* g_words_tail = nullptr;
std::uint64_t g_seed = kDefaultSeed;
std::uint32_t g_scale = 1;
const Case* g_current = nullptr;

/// Writes v in decimal at out (no terminator); returns the digit count.
int put_decimal(std::uint64_t v, char* out) noexcept {
  char rev[20];
  int n = 0;
  do {
    rev[n++] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u);
  for (int i = 0; i < n; ++i) out[i] = rev[n - 1 - i];
  return n;
}

/// Appends x to the list head..tail (registration order).
template <typename T>
void append(T*& head, T*& tail, T* x) noexcept {
  x->next = nullptr;
  if (tail == nullptr) {
    head = x;
  } else {
    tail->next = x;
  }
  tail = x;
}

}  // namespace

void register_case(Case* c) noexcept { append(g_head, g_tail, c); }
void register_words(WordTable* t) noexcept { append(g_words, g_words_tail, t); }

Case* first_case() noexcept { return g_head; }
const WordTable* first_word_table() noexcept { return g_words; }
std::uint64_t seed() noexcept { return g_seed; }
std::uint32_t scale() noexcept { return g_scale; }
void set_seed(std::uint64_t s) noexcept { g_seed = s; }
void set_scale(std::uint32_t s) noexcept { g_scale = s == 0 ? 1 : s; }
void set_current(const Case* c) noexcept { g_current = c; }

void progress(std::uint64_t done, std::uint64_t total) noexcept {
  if (g_scale <= 1u || total < 10u || done == 0u || done > total) return;
  // A tenth boundary is crossed when floor(10 done / total) grows from done - 1 to done.
  if ((10u * done) / total == (10u * (done - 1u)) / total) return;
  char line[160];
  int n = 0;
  const char* head = "progress ";
  for (const char* p = head; *p != '\0'; ++p) line[n++] = *p;
  const char* name = g_current != nullptr ? g_current->name : "?";
  for (const char* p = name; *p != '\0' && n < 100; ++p) line[n++] = *p;
  line[n++] = ' ';
  n += put_decimal(done, line + n);
  line[n++] = '/';
  n += put_decimal(total, line + n);
  line[n++] = '\n';
  line[n] = '\0';
  print(line);
}

bool parse_u64(const char* s, std::uint64_t& out) noexcept {
  if (s == nullptr || *s == '\0') return false;
  std::uint64_t v = 0;
  int base = 10;
  if (s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    s += 2;
    if (*s == '\0') return false;
  }
  for (; *s != '\0' && *s != ' '; ++s) {
    int d;
    if (*s >= '0' && *s <= '9') {
      d = *s - '0';
    } else if (base == 16 && *s >= 'a' && *s <= 'f') {
      d = *s - 'a' + 10;
    } else if (base == 16 && *s >= 'A' && *s <= 'F') {
      d = *s - 'A' + 10;
    } else {
      return false;
    }
    v = v * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(d);
  }
  out = v;
  return true;
}

void apply_options(const char* cmdline) noexcept {
  if (cmdline == nullptr) return;
  for (const char* p = cmdline; *p != '\0'; ++p) {
    const bool at_word = p == cmdline || p[-1] == ' ';
    if (!at_word) continue;
    std::uint64_t v = 0;
    if (p[0] == 's' && p[1] == 'e' && p[2] == 'e' && p[3] == 'd' && p[4] == '=' && parse_u64(p + 5, v)) set_seed(v);
    if (p[0] == 's' && p[1] == 'c' && p[2] == 'a' && p[3] == 'l' && p[4] == 'e' && p[5] == '=' && parse_u64(p + 6, v))
      set_scale(static_cast<std::uint32_t>(v));
  }
}

namespace {

/// `w` (n characters) starts with `key` (NUL-terminated); its length in k.
bool starts_with(const char* w, std::size_t n, const char* key, std::size_t& k) noexcept {
  for (k = 0; key[k] != '\0'; ++k)
    if (k >= n || w[k] != key[k]) return false;
  return true;
}

/// The word (n characters at w) is one the runner or a registered table admits.
bool admitted(const char* w, std::size_t n) noexcept {
  std::uint64_t v = 0;
  std::size_t k = 0;
  if (starts_with(w, n, "seed=", k) || starts_with(w, n, "scale=", k)) return k < n && parse_u64(w + k, v);
  for (const WordTable* t = g_words; t != nullptr; t = t->next) {
    for (std::size_t i = 0; i < t->n; ++i) {
      const char* key = t->words[i];
      if (!starts_with(w, n, key, k)) continue;
      if ((k > 0 && key[k - 1] == '=') ? k < n : k == n) return true;
    }
  }
  return false;
}

}  // namespace

const char* unknown_word(const char* cmdline, std::size_t& n) noexcept {
  n = 0;
  if (cmdline == nullptr) return nullptr;
  const char* p = cmdline;
  bool first = true;
  while (*p != '\0') {
    while (*p == ' ') ++p;
    std::size_t len = 0;
    while (p[len] != '\0' && p[len] != ' ') ++len;
    if (len > 0 && !first && !admitted(p, len)) {
      n = len;
      return p;
    }
    first = false;
    p += len;
  }
  return nullptr;
}

}  // namespace lieact::test
