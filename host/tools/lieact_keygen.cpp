// lieact_keygen: writes a new wire v2 pre-shared key file (docs/wire.md, "Key provisioning").
// Usage: lieact_keygen <file> <key_id> [bytes=32]
#include <lieact/host/tool_main.hpp>
#include <lieact/host/session_key.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

static int tool_main(int argc, char** argv) {
  if (argc < 3 || argc > 4) {
    std::fprintf(stderr, "usage: lieact_keygen <file> <key_id> [bytes=32]\n");
    return 2;
  }
  char* end = nullptr;
  const unsigned long id = std::strtoul(argv[2], &end, 0);
  if (end == argv[2] || *end != '\0' || id > 0xFFFFFFFFul) {
    std::fprintf(stderr, "lieact_keygen: key_id '%s' is not a 32-bit number\n", argv[2]);
    return 2;
  }
  unsigned long bytes = 32;
  if (argc == 4) {
    bytes = std::strtoul(argv[3], &end, 10);
    if (end == argv[3] || *end != '\0') {
      std::fprintf(stderr, "lieact_keygen: bytes '%s' is not a number\n", argv[3]);
      return 2;
    }
  }
  std::string error;
  if (!lieact::host::write_new_session_key(argv[1], static_cast<std::uint32_t>(id), bytes, error)) {
    std::fprintf(stderr, "lieact_keygen: %s\n", error.c_str());
    return 1;
  }
  std::printf("lieact_keygen: wrote %s (key_id 0x%08lx, %lu bytes, mode 0600)\n", argv[1], id, bytes);
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_keygen", [&] { return tool_main(argc, argv); });
}
