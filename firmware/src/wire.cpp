/// Explicit instantiation of the wire codecs for float and double, compiled under the strict
/// warning set on every preset.

#include <lieact/wire/clock_sync.hpp>
#include <lieact/wire/cobs.hpp>
#include <lieact/wire/codec.hpp>
#include <lieact/wire/crc.hpp>
#include <lieact/wire/frames.hpp>

namespace lieact::wire {

namespace {
constexpr std::uint8_t kCheckInput[9] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
}
static_assert(crc32c(kCheckInput, 9) == kCrc32cCheck, "CRC-32C catalogue check value");


template Encoded encode_feature(const FeatureMessage<float>&, std::uint32_t, std::uint8_t*,
                                std::size_t) noexcept;
template Encoded encode_feature(const FeatureMessage<double>&, std::uint32_t, std::uint8_t*,
                                std::size_t) noexcept;
template Decoded<FeatureMessage<float>> decode_feature(const std::uint8_t*, std::size_t) noexcept;
template Decoded<FeatureMessage<double>> decode_feature(const std::uint8_t*, std::size_t) noexcept;
template Encoded encode_command(const Command<float>&, std::uint32_t, std::uint8_t*,
                                std::size_t) noexcept;
template Encoded encode_command(const Command<double>&, std::uint32_t, std::uint8_t*,
                                std::size_t) noexcept;
template Decoded<Command<float>> decode_command(const std::uint8_t*, std::size_t) noexcept;
template Decoded<Command<double>> decode_command(const std::uint8_t*, std::size_t) noexcept;
template Encoded encode_status(const Status<float>&, std::uint32_t, std::uint8_t*,
                               std::size_t) noexcept;
template Encoded encode_status(const Status<double>&, std::uint32_t, std::uint8_t*,
                               std::size_t) noexcept;
template Decoded<Status<float>> decode_status(const std::uint8_t*, std::size_t) noexcept;
template Decoded<Status<double>> decode_status(const std::uint8_t*, std::size_t) noexcept;
template class CobsStreamDecoder<cobs_max_encoded_size(kMaxFrameSize)>;
template class ClockOffsetEstimator<8>;

}  // namespace lieact::wire
