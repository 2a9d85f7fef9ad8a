/// Explicit instantiation of the activation layer for double, compiled under the strict warning
/// set so every template of activation/ is checked on each preset.

#include <lieact/activation/clock64.hpp>
#include <lieact/activation/correspondence.hpp>
#include <lieact/activation/feature.hpp>
#include <lieact/activation/priority_queue.hpp>
#include <lieact/activation/ring_buffer.hpp>
#include <lieact/activation/spsc_queue.hpp>
#include <lieact/activation/time.hpp>

namespace lieact {

template struct Feature<double, Twist<double>>;
template struct Feature<double, Vec3<double>>;
template Feature<double, Twist<double>> combine(const Feature<double, Twist<double>>&,
                                        const Feature<double, Twist<double>>&) noexcept;
template Feature<double, Vec3<double>> combine(const Feature<double, Vec3<double>>&,
                                       const Feature<double, Vec3<double>>&) noexcept;
template double feature_distance(const Feature<double, Twist<double>>&, const Feature<double, Twist<double>>&,
                             double) noexcept;
template double feature_distance(const Feature<double, Vec3<double>>&, const Feature<double, Vec3<double>>&,
                             double) noexcept;
template double weighted_feature_distance(const Feature<double, Twist<double>>&,
                                      const Feature<double, Twist<double>>&, double, double) noexcept;
template SE3<double> apply(const Feature<double, Twist<double>>&) noexcept;
template SO3<double> apply(const Feature<double, Vec3<double>>&) noexcept;
template struct CorrespondenceThresholds<double>;
template Correspondence<double> correspondence(const Feature<double, Twist<double>>&,
                                           const Feature<double, Twist<double>>&,
                                           const CorrespondenceThresholds<double>&) noexcept;
template Correspondence<double> correspondence(const Feature<double, Vec3<double>>&,
                                           const Feature<double, Vec3<double>>&,
                                           const CorrespondenceThresholds<double>&) noexcept;
template class RingBuffer<Feature<double, Twist<double>>, 8>;
template class PriorityQueue<double, 8>;
template class SpscQueue<Feature<double, Twist<double>>, 8>;

}  // namespace lieact
