#include <lieact/host/session_key.hpp>
#include <lieact/wire/key_text.hpp>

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
bool parse_session_key(const std::string& text, SessionKey& out, std::string& error) {
  wire::KeyText k;
  const wire::KeyTextResult r = wire::parse_key_text(text.data(), text.size(), k);
  if (!r.ok()) {
    error = r.line > 0 ? "line " + std::to_string(r.line) + ": " + r.error : std::string(r.error);
    return false;
  }
  out.key_id = k.key_id;
  std::memcpy(out.bytes, k.bytes, sizeof out.bytes);
  out.size = k.size;
  std::memset(k.bytes, 0, sizeof k.bytes);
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
