/// The wire module's scalar-free templates and the CRC-32C catalogue check (the per-scalar
/// codecs: wire_instances.inc).

#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/cobs.hpp>
#include <lieact/wire/crc.hpp>
#include <lieact/wire/frames.hpp>

namespace lieact::wire {

namespace {
constexpr std::uint8_t kCheckInput[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
}
static_assert(crc32c(kCheckInput, 9) == kCrc32cCheck, "CRC-32C catalogue check value");

template class CobsStreamDecoder<cobs_max_encoded_size(kMaxFrameSize)>;
template class ClockOffsetEstimator<8>;

}  // namespace lieact::wire
