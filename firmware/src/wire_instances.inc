// Explicit instantiations of the wire codecs for one scalar, compiled under the strict warning
// set on every preset. Included by the three-line wire_<scalar>.cpp after
// `#define LIEACT_INSTANCE_SCALAR <scalar>`; the scalar-free templates are in wire.cpp, the
// LieFixed codecs the board application needs in control_instances.inc.
#include <lieact/wire/codec.hpp>

namespace lieact::wire {

using S = LIEACT_INSTANCE_SCALAR;

template Encoded encode_feature(const FeatureMessage<S>&, std::uint32_t, std::uint8_t*, std::size_t) noexcept;
template Decoded<FeatureMessage<S>> decode_feature(const std::uint8_t*, std::size_t) noexcept;
template Encoded encode_command(const Command<S>&, std::uint32_t, std::uint8_t*, std::size_t) noexcept;
template Decoded<Command<S>> decode_command(const std::uint8_t*, std::size_t) noexcept;
template Encoded encode_status(const Status<S>&, std::uint32_t, std::uint8_t*, std::size_t) noexcept;
template Decoded<Status<S>> decode_status(const std::uint8_t*, std::size_t) noexcept;

}  // namespace lieact::wire
