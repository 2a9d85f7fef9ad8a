// Explicit instantiations of the activation module for one scalar, compiled under the strict
// warning set so every template of activation/ is checked on each preset (headers declare these
// extern). Included by the three-line activation_<scalar>.cpp after
// `#define LIEACT_INSTANCE_SCALAR <scalar>`.
#include <lieact/activation/clock64.hpp>
#include <lieact/activation/correspondence.hpp>
#include <lieact/activation/feature.hpp>
#include <lieact/activation/priority_queue.hpp>
#include <lieact/activation/ring_buffer.hpp>
#include <lieact/activation/spsc_queue.hpp>
#include <lieact/activation/time.hpp>

namespace lieact {

using S = LIEACT_INSTANCE_SCALAR;

template struct Feature<S, Twist<S>>;
template struct Feature<S, Vec3<S>>;
template Feature<S, Twist<S>> combine(const Feature<S, Twist<S>>&,
                                        const Feature<S, Twist<S>>&) noexcept;
template Feature<S, Vec3<S>> combine(const Feature<S, Vec3<S>>&,
                                       const Feature<S, Vec3<S>>&) noexcept;
template S feature_distance(const Feature<S, Twist<S>>&, const Feature<S, Twist<S>>&,
                             S) noexcept;
template S feature_distance(const Feature<S, Vec3<S>>&, const Feature<S, Vec3<S>>&,
                             S) noexcept;
template S weighted_feature_distance(const Feature<S, Twist<S>>&,
                                      const Feature<S, Twist<S>>&, S, S) noexcept;
template SE3<S> apply(const Feature<S, Twist<S>>&) noexcept;
template SO3<S> apply(const Feature<S, Vec3<S>>&) noexcept;
template struct CorrespondenceThresholds<S>;
template Correspondence<S> correspondence(const Feature<S, Twist<S>>&,
                                           const Feature<S, Twist<S>>&,
                                           const CorrespondenceThresholds<S>&) noexcept;
template Correspondence<S> correspondence(const Feature<S, Vec3<S>>&,
                                           const Feature<S, Vec3<S>>&,
                                           const CorrespondenceThresholds<S>&) noexcept;
template class RingBuffer<Feature<S, Twist<S>>, 8>;
template class PriorityQueue<S, 8>;
template class SpscQueue<Feature<S, Twist<S>>, 8>;

}  // namespace lieact
