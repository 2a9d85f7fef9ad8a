// lieact_keygen: writes a new wire v2 pre-shared key file (docs/wire.md, "Key provisioning").
// Usage: lieact_keygen <file> <key_id> [bytes=32]   (lieact_keygen --help)
#include <lieact/host/cli.hpp>
#include <lieact/host/session_key.hpp>

#include <cstdio>
#include <string>

static int tool_main(int argc, char** argv) {
  std::string path;
  long long id = 0, bytes = 32;
  lieact::host::cli::App app("lieact_keygen", "Writes a new wire v2 pre-shared key file (mode 0600; docs/wire.md).",
                             {{0, "the key file was written"}, {1, "the key file cannot be written (or bytes is refused)"}});
  app.add_option("file", path, "the key file to write (must not exist)")->required();
  app.add_option("key_id", id, "the key's 32-bit id, decimal or 0x...")->required()->transform(lieact::host::cli::any_base(0, 0xFFFFFFFFll));
  app.add_option("bytes", bytes, "key length in bytes")->capture_default_str()->transform(lieact::host::cli::whole(0));
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
  std::string error;
  if (!lieact::host::write_new_session_key(path, static_cast<std::uint32_t>(id), static_cast<std::size_t>(bytes), error)) {
    std::fprintf(stderr, "lieact_keygen: %s\n", error.c_str());
    return 1;
  }
  std::printf("lieact_keygen: wrote %s (key_id 0x%08llx, %lld bytes, mode 0600)\n", path.c_str(), id, bytes);
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_keygen", [&] { return tool_main(argc, argv); });
}
