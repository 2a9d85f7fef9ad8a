/// Explicit instantiation of the activation layer for float, compiled under the strict warning
/// set so every template of activation/ is checked on each preset.

#include <lieact/activation/clock64.hpp>
#include <lieact/activation/correspondence.hpp>
#include <lieact/activation/feature.hpp>
#include <lieact/activation/priority_queue.hpp>
#include <lieact/activation/ring_buffer.hpp>
#include <lieact/activation/spsc_queue.hpp>
#include <lieact/activation/time.hpp>

namespace lieact {

template struct Feature<float, Twist<float>>;
template struct Feature<float, Vec3<float>>;
template Feature<float, Twist<float>> combine(const Feature<float, Twist<float>>&,
                                        const Feature<float, Twist<float>>&) noexcept;
template Feature<float, Vec3<float>> combine(const Feature<float, Vec3<float>>&,
                                       const Feature<float, Vec3<float>>&) noexcept;
template float feature_distance(const Feature<float, Twist<float>>&, const Feature<float, Twist<float>>&,
                             float) noexcept;
template float feature_distance(const Feature<float, Vec3<float>>&, const Feature<float, Vec3<float>>&,
                             float) noexcept;
template float weighted_feature_distance(const Feature<float, Twist<float>>&,
                                      const Feature<float, Twist<float>>&, float, float) noexcept;
template SE3<float> apply(const Feature<float, Twist<float>>&) noexcept;
template SO3<float> apply(const Feature<float, Vec3<float>>&) noexcept;
template struct CorrespondenceThresholds<float>;
template Correspondence<float> correspondence(const Feature<float, Twist<float>>&,
                                           const Feature<float, Twist<float>>&,
                                           const CorrespondenceThresholds<float>&) noexcept;
template Correspondence<float> correspondence(const Feature<float, Vec3<float>>&,
                                           const Feature<float, Vec3<float>>&,
                                           const CorrespondenceThresholds<float>&) noexcept;
template class RingBuffer<Feature<float, Twist<float>>, 8>;
template class PriorityQueue<float, 8>;
template class SpscQueue<Feature<float, Twist<float>>, 8>;

}  // namespace lieact
