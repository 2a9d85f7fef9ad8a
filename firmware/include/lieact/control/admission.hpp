#pragma once
#include <lieact/config.hpp>

#include <lieact/activation/feature.hpp>
#include <lieact/activation/time.hpp>
#include <lieact/control/types.hpp>
#include <lieact/lie/se3.hpp>

/// The control task's admission rules for an activation feature, as a free function of the
/// configuration, so that a sender (the association layer, host/association) applies exactly
/// the bounds the task applies and never sends what it would refuse.
///
/// The checks, in the task's order (ControlTask::handle_feature, docs/control.md):
///   time span fresh (check_time against cfg.freshness) -> Stale / Future / InvalidTime;
///   span no longer than cfg.max_span_ns -> LongSpan;
///   not ending before the feature target in force (`last_end`) -> Older;
///   s and p finite -> NonFinite;
///   |s.w| <= max_feature_rotation, |s.v| <= max_feature_translation -> TooLarge;
///   p rigid (model.check_target, tolerance 1e-4) -> NotRigid;
///   the target exp(s) p (eq. 3.2) rigid and inside the model's workspace -> NonFinite /
///   NotRigid / OutOfWorkspace.
/// State-dependent refusals (BadState: not synced, stopped, jogging) are the task's alone.
/// No heap, no exceptions; usable on the boards.

namespace lieact::control {

template <typename S>
struct FeatureAdmission {
  bool accepted = false;
  Reject reason = Reject::Stale;  ///< meaningful when !accepted
  SE3<S> target{};                ///< exp(s) p when accepted
};

/// Applies the admission rules to feature f at controller time now. `last_end`: the end of the
/// span of the last accepted feature, or nullptr when none was accepted yet.
template <typename Pose, int N, typename Plan>
[[nodiscard]] FeatureAdmission<Pose> admit_feature(const ControlConfig<Pose, N, Plan>& cfg, const FeatureSE3<Pose>& f,
                                                TimeNs now, const TimeNs* last_end) noexcept {
  FeatureAdmission<Pose> a;
  switch (check_time(f.t, now, cfg.freshness)) {
    case TimeCheck::Ok: break;
    case TimeCheck::Stale: a.reason = Reject::Stale; return a;
    case TimeCheck::Future: a.reason = Reject::Future; return a;
    case TimeCheck::Invalid: a.reason = Reject::InvalidTime; return a;
  }
  if (f.t.end - f.t.begin > cfg.max_span_ns) {
    a.reason = Reject::LongSpan;
    return a;
  }
  if (last_end != nullptr && f.t.end < *last_end) {
    a.reason = Reject::Older;
    return a;
  }
  if (!f.s.allFinite() || !f.p.rotation_matrix().allFinite() || !f.p.translation().allFinite()) {
    a.reason = Reject::NonFinite;
    return a;
  }
  using T = ScalarTraits<Pose>;
  const Vec3<Pose> w = f.s.template head<3>();
  const Vec3<Pose> v = f.s.template tail<3>();
  if (T::sqrt(w.squaredNorm()) > cfg.max_feature_rotation || T::sqrt(v.squaredNorm()) > cfg.max_feature_translation) {
    a.reason = Reject::TooLarge;
    return a;
  }
  const Pose tol = ::lieact::detail::lit<Pose>(1e-4);
  const KinError at_p = cfg.model.check_target(f.p, tol);
  if (at_p == KinError::NotRigid) {
    a.reason = Reject::NotRigid;
    return a;
  }
  // Bounded scalars: a zero activation (a pose target) gives exp(0) p = p bit for bit (exp(0)
  // is the exact identity and every entry of I p one exactly rounded sum of p's own entry), so
  // the target is p and its check the one just made (issue 16: an SE3 exp, a product and a
  // second check a feature; admission_zero_activation_target_is_the_context checks the identity).
  if constexpr (ScalarTraits<Pose>::bounded) {
    bool zero = true;
    for (int i = 0; i < 6; ++i) zero = zero && f.s(i) == Pose(0);
    if (zero) {
      if (at_p != KinError::None) {
        a.reason = at_p == KinError::NonFinite ? Reject::NonFinite : Reject::OutOfWorkspace;
        return a;
      }
      a.accepted = true;
      a.target = f.p;
      return a;
    }
  }
  const SE3<Pose> t = apply(f);
  switch (cfg.model.check_target(t, tol)) {
    case KinError::None: break;
    case KinError::NonFinite: a.reason = Reject::NonFinite; return a;
    case KinError::NotRigid: a.reason = Reject::NotRigid; return a;
    default: a.reason = Reject::OutOfWorkspace; return a;
  }
  a.accepted = true;
  a.target = t;
  return a;
}

}  // namespace lieact::control
