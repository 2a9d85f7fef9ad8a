/// CRC-32C against the published catalogue parameters and the iSCSI test vectors
/// (RFC 3720 appendix B.4), and COBS against the known vectors of Cheshire and Baker's scheme
/// (including 254/255-byte runs and zero bytes), decoder rejections, in-place decoding,
/// stream reassembly and seeded round trips.

#include <lieact/wire/cobs.hpp>
#include <lieact/wire/crc.hpp>
#include <lieact/wire/frames.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include <cstdint>
#include <cstring>

using namespace lieact::wire;
using lieact::test::Rng;
using lieact::test::rng_for;

namespace {

using lieact::test::cases;
using lieact::test::bytes_equal;

/// Encodes src, compares with want, decodes want and compares with src.
bool cobs_vector(const std::uint8_t* src, std::size_t n, const std::uint8_t* want, std::size_t nw) {
  std::uint8_t enc[600];
  std::uint8_t dec[600];
  const CobsResult e = cobs_encode(src, n, enc, sizeof enc);
  if (!e.ok() || !bytes_equal(enc, e.size, want, nw)) return false;
  if (e.size > cobs_max_encoded_size(n)) return false;
  const CobsResult d = cobs_decode(want, nw, dec, sizeof dec);
  return d.ok() && bytes_equal(dec, d.size, src, n);
}

}  // namespace

LIEACT_TEST(crc32c_catalogue_check_value) {
  const std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  LIEACT_CHECK(crc32c(check, sizeof check) == 0xE3069283u);
  LIEACT_CHECK(kCrc32cCheck == 0xE3069283u);
  // Residue: the register after the message and its CRC (little-endian) is 0xB798B438.
  std::uint8_t with_crc[13];
  std::memcpy(with_crc, check, 9);
  const std::uint32_t c = crc32c(check, 9);
  for (int k = 0; k < 4; ++k) with_crc[9 + k] = static_cast<std::uint8_t>(c >> (8 * k));
  LIEACT_CHECK(crc32c_update(kCrc32cInit, with_crc, 13) == 0xB798B438u);
  LIEACT_CHECK(crc32c(check, 0) == 0u);
  // Incremental feeding equals one pass.
  std::uint32_t reg = kCrc32cInit;
  reg = crc32c_update(reg, check, 4);
  reg = crc32c_update(reg, check + 4, 5);
  LIEACT_CHECK(crc32c_finish(reg) == 0xE3069283u);
}

LIEACT_TEST(crc32c_rfc3720_vectors) {
  std::uint8_t b[32];
  std::memset(b, 0, sizeof b);
  LIEACT_CHECK(crc32c(b, 32) == 0x8A9136AAu);
  std::memset(b, 0xFF, sizeof b);
  LIEACT_CHECK(crc32c(b, 32) == 0x62A8AB43u);
  for (int i = 0; i < 32; ++i) b[i] = static_cast<std::uint8_t>(i);
  LIEACT_CHECK(crc32c(b, 32) == 0x46DD794Eu);
  for (int i = 0; i < 32; ++i) b[i] = static_cast<std::uint8_t>(31 - i);
  LIEACT_CHECK(crc32c(b, 32) == 0x113FDB5Cu);
}

// The 64-byte table of a size-bound image (LIEACT_WIRE_CRC32C_NIBBLE): the catalogue's check
// value and residue, an RFC 3720 vector, and the byte table's register on seeded random
// buffers of 0-300 bytes fed in random chunks.
LIEACT_TEST(crc32c_nibble_table_agrees) {
  const std::uint8_t check[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  LIEACT_CHECK(crc32c_finish(crc32c_update_nibble(kCrc32cInit, check, 9)) == 0xE3069283u);
  std::uint8_t with_crc[13];
  std::memcpy(with_crc, check, 9);
  const std::uint32_t c = crc32c(check, 9);
  for (int i = 0; i < 4; ++i) with_crc[9 + i] = static_cast<std::uint8_t>(c >> (8 * i));
  LIEACT_CHECK(crc32c_update_nibble(kCrc32cInit, with_crc, 13) == 0xB798B438u);
  std::uint8_t b[300];
  std::memset(b, 0xFF, 32);
  LIEACT_CHECK(crc32c_finish(crc32c_update_nibble(kCrc32cInit, b, 32)) == 0x62A8AB43u);
  Rng rng = rng_for(302);
  bool ok = true;
  for (int k = 0; k < cases(500, 50); ++k) {
    const std::size_t n = rng.below(301);
    for (std::size_t i = 0; i < n; ++i) b[i] = static_cast<std::uint8_t>(rng.below(256));
    const std::size_t cut = n == 0 ? 0 : rng.below(static_cast<std::uint32_t>(n));
    const std::uint32_t reg0 = static_cast<std::uint32_t>(rng.next_u64());
    const std::uint32_t nib = crc32c_update_nibble(crc32c_update_nibble(reg0, b, cut), b + cut, n - cut);
    ok = ok && nib == crc32c_update(reg0, b, n);
  }
  LIEACT_CHECK(ok);
}

LIEACT_TEST(cobs_known_vectors_short) {
  const std::uint8_t e0[] = {0x01};
  LIEACT_CHECK(cobs_vector(nullptr, 0, e0, 1));
  const std::uint8_t s1[] = {0x00};
  const std::uint8_t e1[] = {0x01, 0x01};
  LIEACT_CHECK(cobs_vector(s1, 1, e1, 2));
  const std::uint8_t s2[] = {0x00, 0x00};
  const std::uint8_t e2[] = {0x01, 0x01, 0x01};
  LIEACT_CHECK(cobs_vector(s2, 2, e2, 3));
  const std::uint8_t s3[] = {0x00, 0x11, 0x00};
  const std::uint8_t e3[] = {0x01, 0x02, 0x11, 0x01};
  LIEACT_CHECK(cobs_vector(s3, 3, e3, 4));
  const std::uint8_t s4[] = {0x11, 0x22, 0x00, 0x33};
  const std::uint8_t e4[] = {0x03, 0x11, 0x22, 0x02, 0x33};
  LIEACT_CHECK(cobs_vector(s4, 4, e4, 5));
  const std::uint8_t s5[] = {0x11, 0x22, 0x33, 0x44};
  const std::uint8_t e5[] = {0x05, 0x11, 0x22, 0x33, 0x44};
  LIEACT_CHECK(cobs_vector(s5, 4, e5, 5));
  const std::uint8_t s6[] = {0x11, 0x00, 0x00, 0x00};
  const std::uint8_t e6[] = {0x02, 0x11, 0x01, 0x01, 0x01};
  LIEACT_CHECK(cobs_vector(s6, 4, e6, 5));
}

LIEACT_TEST(cobs_known_vectors_long_runs) {
  std::uint8_t src[300];
  std::uint8_t want[300];
  // 01..FE (254 non-zero bytes) -> FF 01..FE: no trailing 0x01 block.
  for (int i = 0; i < 254; ++i) src[i] = static_cast<std::uint8_t>(i + 1);
  want[0] = 0xFF;
  for (int i = 0; i < 254; ++i) want[1 + i] = static_cast<std::uint8_t>(i + 1);
  LIEACT_CHECK(cobs_vector(src, 254, want, 255));
  // The decoder also accepts the form with a final empty block: FF 01..FE 01.
  want[255] = 0x01;
  std::uint8_t dec[300];
  CobsResult d = cobs_decode(want, 256, dec, sizeof dec);
  LIEACT_CHECK(d.ok() && bytes_equal(dec, d.size, src, 254));
  // 00 01..FE (255 bytes) -> 01 FF 01..FE.
  src[0] = 0;
  for (int i = 0; i < 254; ++i) src[1 + i] = static_cast<std::uint8_t>(i + 1);
  want[0] = 0x01;
  want[1] = 0xFF;
  for (int i = 0; i < 254; ++i) want[2 + i] = static_cast<std::uint8_t>(i + 1);
  LIEACT_CHECK(cobs_vector(src, 255, want, 256));
  // 01..FF (255 bytes) -> FF 01..FE 02 FF.
  for (int i = 0; i < 255; ++i) src[i] = static_cast<std::uint8_t>(i + 1);
  want[0] = 0xFF;
  for (int i = 0; i < 254; ++i) want[1 + i] = static_cast<std::uint8_t>(i + 1);
  want[255] = 0x02;
  want[256] = 0xFF;
  LIEACT_CHECK(cobs_vector(src, 255, want, 257));
  // 02..FF 00 (255 bytes) -> FF 02..FF 01 01.
  for (int i = 0; i < 254; ++i) src[i] = static_cast<std::uint8_t>(i + 2);
  src[254] = 0;
  want[0] = 0xFF;
  for (int i = 0; i < 254; ++i) want[1 + i] = static_cast<std::uint8_t>(i + 2);
  want[255] = 0x01;
  want[256] = 0x01;
  LIEACT_CHECK(cobs_vector(src, 255, want, 257));
  // 03..FF 00 01 (255 bytes) -> FE 03..FF 02 01.
  for (int i = 0; i < 253; ++i) src[i] = static_cast<std::uint8_t>(i + 3);
  src[253] = 0;
  src[254] = 1;
  want[0] = 0xFE;
  for (int i = 0; i < 253; ++i) want[1 + i] = static_cast<std::uint8_t>(i + 3);
  want[254] = 0x02;
  want[255] = 0x01;
  LIEACT_CHECK(cobs_vector(src, 255, want, 256));
}

LIEACT_TEST(cobs_decoder_rejections) {
  std::uint8_t out[16];
  LIEACT_CHECK(cobs_decode(out, 0, out, sizeof out).error == CobsError::Empty);
  const std::uint8_t zero_code[] = {0x02, 0x11, 0x00, 0x01};
  LIEACT_CHECK(cobs_decode(zero_code, 4, out, sizeof out).error == CobsError::ZeroByte);
  const std::uint8_t zero_data[] = {0x03, 0x11, 0x00};
  LIEACT_CHECK(cobs_decode(zero_data, 3, out, sizeof out).error == CobsError::ZeroByte);
  const std::uint8_t truncated[] = {0x05, 0x11, 0x22};
  LIEACT_CHECK(cobs_decode(truncated, 3, out, sizeof out).error == CobsError::Truncated);
  const std::uint8_t fine[] = {0x03, 0x11, 0x22, 0x02, 0x33};
  LIEACT_CHECK(cobs_decode(fine, 5, out, 3).error == CobsError::Overflow);  // needs 4
  LIEACT_CHECK(cobs_decode(fine, 5, out, 4).ok());
  const std::uint8_t src[] = {0x11, 0x22, 0x00, 0x33};
  LIEACT_CHECK(cobs_encode(src, 4, out, 4).error == CobsError::Overflow);
  LIEACT_CHECK(cobs_encode(src, 4, out, 0).error == CobsError::Overflow);
  LIEACT_CHECK(cobs_encode(src, 4, out, 5).ok());
  LIEACT_CHECK(std::strcmp(to_string(CobsError::Truncated), "truncated block") == 0);
}

LIEACT_TEST(cobs_round_trips_in_place) {
  Rng rng = rng_for(301);
  const int n = cases(2000, 100);
  bool ok = true;
  std::uint8_t src[600];
  std::uint8_t buf[700];
  for (int c = 0; c < n; ++c) {
    const std::size_t len = rng.below(600);
    const std::uint32_t zero_odds = 1 + rng.below(300);  // from zero-dense to zero-free
    for (std::size_t i = 0; i < len; ++i)
      src[i] = rng.below(zero_odds) == 0 ? 0 : static_cast<std::uint8_t>(1 + rng.below(255));
    const CobsResult e = cobs_encode(src, len, buf, sizeof buf);
    ok = ok && e.ok() && e.size <= cobs_max_encoded_size(len);
    for (std::size_t i = 0; i < e.size; ++i) ok = ok && buf[i] != 0;
    const CobsResult d = cobs_decode(buf, e.size, buf, sizeof buf);  // in place
    ok = ok && d.ok() && bytes_equal(buf, d.size, src, len);
  }
  LIEACT_CHECK(ok);
}

LIEACT_TEST(cobs_stream_decoder) {
  CobsStreamDecoder<16> s;
  // Leading delimiters are skipped, then two frames, then an overflowing one, then a good one.
  const std::uint8_t stream[] = {0x00, 0x00, 0x03, 0x11, 0x22, 0x02, 0x33, 0x00,
                                 0x01, 0x01, 0x00};
  int frames = 0;
  for (std::uint8_t b : stream) {
    const auto ev = s.feed(b);
    LIEACT_CHECK(ev != CobsStreamDecoder<16>::Event::Error);
    if (ev == CobsStreamDecoder<16>::Event::Frame) {
      ++frames;
      if (frames == 1) {
        const std::uint8_t want[] = {0x11, 0x22, 0x00, 0x33};
        LIEACT_CHECK(bytes_equal(s.frame(), s.frame_size(), want, 4));
      } else {
        const std::uint8_t want[] = {0x00};
        LIEACT_CHECK(bytes_equal(s.frame(), s.frame_size(), want, 1));
      }
    }
  }
  LIEACT_CHECK(frames == 2);
  for (int i = 0; i < 20; ++i) LIEACT_CHECK(s.feed(0x05) == CobsStreamDecoder<16>::Event::None);
  LIEACT_CHECK(s.feed(0x00) == CobsStreamDecoder<16>::Event::Error);
  LIEACT_CHECK(s.error() == CobsError::Overflow);
  const std::uint8_t bad[] = {0x05, 0x11, 0x00};
  CobsStreamDecoder<16>::Event last = CobsStreamDecoder<16>::Event::None;
  for (std::uint8_t b : bad) last = s.feed(b);
  LIEACT_CHECK(last == CobsStreamDecoder<16>::Event::Error && s.error() == CobsError::Truncated);
  const std::uint8_t good[] = {0x02, 0x42, 0x00};
  for (std::uint8_t b : good) last = s.feed(b);
  LIEACT_CHECK(last == CobsStreamDecoder<16>::Event::Frame && s.frame_size() == 1 &&
               s.frame()[0] == 0x42);
}

// A whole frame on a byte stream: delimiter, the COBS bytes, delimiter. After line noise
// that ends without a delimiter the leading one cuts the noise off: the frame itself still
// arrives (the noise is reported as one bad frame).
LIEACT_TEST(cobs_frame_delimited_and_survives_noise) {
  const std::uint8_t src[] = {0x11, 0x22, 0x00, 0x33};
  std::uint8_t out[16];
  const CobsResult f = cobs_frame(src, 4, out, sizeof out);
  const std::uint8_t want[] = {0x00, 0x03, 0x11, 0x22, 0x02, 0x33, 0x00};
  LIEACT_CHECK(f.ok() && bytes_equal(out, f.size, want, sizeof want));
  LIEACT_CHECK(cobs_frame(src, 4, out, 6).error == CobsError::Overflow);  // needs 7
  LIEACT_CHECK(cobs_frame(src, 4, out, 2).error == CobsError::Overflow);
  LIEACT_CHECK(cobs_frame(src, 4, out, 7).ok());
  CobsStreamDecoder<16> s;
  const std::uint8_t noise[] = {0x07, 0x55, 0x66};  // a cut-off block, no delimiter
  for (std::uint8_t b : noise) LIEACT_CHECK(s.feed(b) == CobsStreamDecoder<16>::Event::None);
  int frames = 0;
  int errors = 0;
  for (std::size_t i = 0; i < f.size; ++i) {
    const auto ev = s.feed(out[i]);
    if (ev == CobsStreamDecoder<16>::Event::Error) ++errors;
    if (ev == CobsStreamDecoder<16>::Event::Frame) {
      ++frames;
      LIEACT_CHECK(bytes_equal(s.frame(), s.frame_size(), src, 4));
    }
  }
  LIEACT_CHECK(frames == 1 && errors == 1);
}
