#include <lieact/host/session_key.hpp>

#include <fcntl.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace lieact::host {
namespace {

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

bool parse_u32(const std::string& s, std::uint32_t& v) {
  if (s.empty()) return false;
  std::uint64_t acc = 0;
  std::size_t i = 0;
  int base = 10;
  if (s.size() > 2 && s[0] == '0' && (s[1] == 'x' || s[1] == 'X')) {
    base = 16;
    i = 2;
  }
  for (; i < s.size(); ++i) {
    const int d = hex_digit(s[i]);
    if (d < 0 || d >= base) return false;
    acc = acc * static_cast<std::uint64_t>(base) + static_cast<std::uint64_t>(d);
    if (acc > 0xFFFFFFFFull) return false;
  }
  v = static_cast<std::uint32_t>(acc);
  return true;
}

}  // namespace

bool parse_session_key(const std::string& text, SessionKey& out, std::string& error) {
  std::istringstream in(text);
  std::string line;
  int number = 0;
  bool have_id = false;
  bool have_key = false;
  SessionKey k;
  while (std::getline(in, line)) {
    ++number;
    const std::size_t hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream words(line);
    std::string name, value, extra;
    if (!(words >> name)) continue;
    const std::string where = "line " + std::to_string(number) + ": ";
    if (!(words >> value) || (words >> extra)) {
      error = where + "expected '<name> <value>'";
      return false;
    }
    if (name == "key_id") {
      if (have_id || !parse_u32(value, k.key_id)) {
        error = where + (have_id ? "key_id given twice" : "key_id is not a 32-bit number");
        return false;
      }
      have_id = true;
    } else if (name == "key") {
      if (have_key || value.size() % 2 != 0 || value.size() < 2 * wire::kMinKeySize ||
          value.size() > 2 * wire::kMaxKeySize) {
        error = where + (have_key ? "key given twice" : "key must be 32..128 hex digits (16..64 bytes)");
        return false;
      }
      for (std::size_t i = 0; i < value.size(); i += 2) {
        const int hi = hex_digit(value[i]);
        const int lo = hex_digit(value[i + 1]);
        if (hi < 0 || lo < 0) {
          error = where + "key is not hexadecimal";
          return false;
        }
        k.bytes[i / 2] = static_cast<std::uint8_t>(hi * 16 + lo);
      }
      k.size = value.size() / 2;
      have_key = true;
    } else {
      error = where + "unknown name '" + name + "'";
      return false;
    }
  }
  if (!have_id || !have_key) {
    error = have_id ? "no key line" : "no key_id line";
    return false;
  }
  out = k;
  return true;
}

bool load_session_key(const std::string& path, SessionKey& out, std::string& error) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  if ((st.st_mode & 077) != 0) {
    error = path + ": readable or writable by group or others (chmod 600 it)";
    return false;
  }
  std::ifstream f(path);
  std::stringstream text;
  text << f.rdbuf();
  if (!f) {
    error = path + ": cannot read";
    return false;
  }
  if (!parse_session_key(text.str(), out, error)) {
    error = path + ": " + error;
    return false;
  }
  return true;
}

bool write_new_session_key(const std::string& path, std::uint32_t key_id, std::size_t size, std::string& error) {
  if (size < wire::kMinKeySize || size > wire::kMaxKeySize) {
    error = "key size must be 16..64 bytes";
    return false;
  }
  std::uint8_t key[wire::kMaxKeySize];
  std::size_t got = 0;
  while (got < size) {
    const ssize_t r = ::getrandom(key + got, size - got, 0);
    if (r < 0) {
      if (errno == EINTR) continue;
      error = std::string("getrandom: ") + std::strerror(errno);
      return false;
    }
    got += static_cast<std::size_t>(r);
  }
  char head[96];
  std::snprintf(head, sizeof head, "# lieact wire v2 pre-shared key (secret)\nkey_id 0x%08x\nkey ", key_id);
  std::string text = head;
  static const char* hex = "0123456789abcdef";
  for (std::size_t i = 0; i < size; ++i) {
    text += hex[key[i] >> 4];
    text += hex[key[i] & 15];
  }
  text += '\n';
  std::memset(key, 0, sizeof key);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0600);
  if (fd < 0) {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size());
  ::close(fd);
  if (!ok) error = path + ": short write";
  return ok;
}

}  // namespace lieact::host
