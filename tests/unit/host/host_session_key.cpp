/// Wire v2 key files (host/include/lieact/host/session_key.hpp): the committed test key,
/// malformed files refused with the line, permissions enforced, generated keys round-trip.
#include <lieact/host/session_key.hpp>
#include <lieact_test/test.hpp>

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

using lieact::host::SessionKey;

namespace {
bool parses(const std::string& text, std::string* error = nullptr) {
  SessionKey k;
  std::string e;
  const bool ok = lieact::host::parse_session_key(text, k, e);
  if (error) *error = e;
  return ok;
}
std::string temp_path(const char* name) {
  return std::string("/tmp/lieact_key_test_") + std::to_string(::getpid()) + "_" + name;
}
}  // namespace

LIEACT_TEST(key_file_committed_test_key) {
  std::ifstream f(LIEACT_TEST_KEY_FILE);
  std::stringstream t;
  t << f.rdbuf();
  SessionKey k;
  std::string e;
  LIEACT_CHECK(lieact::host::parse_session_key(t.str(), k, e));
  LIEACT_CHECK(k.key_id == 0x2Au && k.size == 32);
  for (std::size_t i = 0; i < k.size; ++i) LIEACT_CHECK(k.bytes[i] == i);
}

LIEACT_TEST(key_file_refuses_malformed) {
  const std::string key = "key 000102030405060708090a0b0c0d0e0f\n";
  LIEACT_CHECK(parses("key_id 7\n" + key));
  LIEACT_CHECK(parses("# c\n\nkey_id 0x10 # id\n" + key));
  std::string e;
  LIEACT_CHECK(!parses(key, &e) && e == "no key_id line");
  LIEACT_CHECK(!parses("key_id 7\n", &e) && e == "no key line");
  LIEACT_CHECK(!parses("key_id 7\nkey 0001020304050607\n", &e) && e.find("line 2") == 0);  // 8 bytes
  LIEACT_CHECK(!parses("key_id 7\nkey 000102030405060708090a0b0c0d0e0g\n"));
  LIEACT_CHECK(!parses("key_id 7\nkey 000102030405060708090a0b0c0d0e0\n"));  // odd
  LIEACT_CHECK(!parses("key_id 0x100000000\n" + key));
  LIEACT_CHECK(!parses("key_id abc\n" + key));
  LIEACT_CHECK(!parses("key_id 7\nkey_id 8\n" + key));
  LIEACT_CHECK(!parses("key_id 7 8\n" + key));
  LIEACT_CHECK(!parses("keyid 7\n" + key, &e) && e.find("unknown name") != std::string::npos);
  LIEACT_CHECK(!parses("key_id 7\nkey " + std::string(130, 'a') + "\n"));  // 65 bytes
}

LIEACT_TEST(key_file_generated_and_permissions) {
  const std::string path = temp_path("gen");
  std::remove(path.c_str());
  std::string e;
  LIEACT_CHECK(lieact::host::write_new_session_key(path, 0xBEEF, 32, e));
  LIEACT_CHECK(!lieact::host::write_new_session_key(path, 0xBEEF, 32, e));  // no overwrite
  LIEACT_CHECK(!lieact::host::write_new_session_key(path + "x", 1, 8, e));   // too short
  SessionKey a;
  LIEACT_CHECK(lieact::host::load_session_key(path, a, e));
  LIEACT_CHECK(a.key_id == 0xBEEFu && a.size == 32);
  ::chmod(path.c_str(), 0644);
  SessionKey b;
  LIEACT_CHECK(!lieact::host::load_session_key(path, b, e) && e.find("chmod 600") != std::string::npos);
  std::remove(path.c_str());
  // Two generated keys differ.
  const std::string p2 = temp_path("gen2");
  std::remove(p2.c_str());
  LIEACT_CHECK(lieact::host::write_new_session_key(path, 1, 32, e) && lieact::host::write_new_session_key(p2, 1, 32, e));
  SessionKey c, d;
  LIEACT_CHECK(lieact::host::load_session_key(path, c, e) && lieact::host::load_session_key(p2, d, e));
  bool differ = false;
  for (std::size_t i = 0; i < 32; ++i) differ = differ || c.bytes[i] != d.bytes[i];
  LIEACT_CHECK(differ);
  std::remove(path.c_str());
  std::remove(p2.c_str());
}
