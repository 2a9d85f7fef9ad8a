#pragma once
#include <lieact/config.hpp>

#include <lieact/kinematics/chain.hpp>
#include <lieact/kinematics/dh.hpp>
#include <lieact/kinematics/error.hpp>
#include <lieact/kinematics/limits.hpp>
#include <lieact/lie/se3.hpp>

#include <array>
#include <bit>
#include <cstdint>
#include <cstring>
#include <type_traits>

/// Robot models: kinematic chain, joint limits, Cartesian limits and the workspace the control
/// task accepts targets in. Board builds use the compile-time tables of
/// `lieact/kinematics/models/*.hpp`, generated on the host from `host/data/robots/*.json` by
/// `host/tools/gen_robot_models` (docs/kinematics.md lists where each value comes from and
/// which are conservative choices of ours).

namespace lieact {

/// Bounds on the Euclidean norms of the tool's linear and angular velocity, acceleration and
/// jerk (m/s, m/s^2, m/s^3, rad/s, rad/s^2, rad/s^3); the fields of MotionLimits.
template <typename S>
struct CartesianLimits {
  S v_lin;
  S a_lin;
  S j_lin;
  S v_ang;
  S a_ang;
  S j_ang;
};

/// Targets (tool origin, base frame) are accepted inside a vertical cylinder shell about the
/// base z axis, r_min <= sqrt(x^2 + y^2) <= r_max, z_min <= z <= z_max, intersected with the
/// ball of radius `reach` about `center` (the shoulder). r_min keeps targets away from the
/// shoulder singularity (wrist point on axis 1).
template <typename S>
struct Workspace {
  S r_min;
  S r_max;
  S z_min;
  S z_max;
  S reach;
  Vec3<S> center;

  [[nodiscard]] bool contains(const Vec3<S>& p) const noexcept {
    const S r2 = p(0) * p(0) + p(1) * p(1);
    return r2 >= r_min * r_min && r2 <= r_max * r_max && p(2) >= z_min && p(2) <= z_max &&
           (p - center).squaredNorm() <= reach * reach;
  }
};

/// Joint indices (0-based, -1 = not classified) of the classical singularities of a 6R arm
/// (see SingularityReport in inverse.hpp): shoulder axis, the two parallel arm axes (upper arm
/// and elbow), and the three wrist axes.
struct SingularityGeometry {
  int shoulder = -1;
  int upper_arm = -1;
  int elbow = -1;
  int wrist[3] = {-1, -1, -1};
};

template <typename S, int N>
struct RobotModel {
  const char* name;
  Chain<S, N> chain;
  JointLimits<S, N> limits;
  CartesianLimits<S> cartesian;
  Workspace<S> workspace;
  SingularityGeometry geometry;
  JointVector<S, N> ready;  ///< a regular configuration well inside the limits

  /// NonFinite / OutsideLimits for joint positions (see JointLimits::check_position).
  [[nodiscard]] KinError check_joints(const JointVector<S, N>& q, int* joint = nullptr) const noexcept {
    return limits.check_position(q, joint);
  }
  /// NonFinite, NotRigid (rotation off by more than tol), OutsideWorkspace for the tool origin.
  [[nodiscard]] KinError check_target(const SE3<S>& base_T_tool, S tol) const noexcept {
    using T = ScalarTraits<S>;
    const Mat3<S>& r = base_T_tool.rotation_matrix();
    if (!detail::all_finite(r) || !detail::all_finite(base_T_tool.translation())) return KinError::NonFinite;
#if !defined(LIEACT_SIZE_OVER_SPEED)  // (left out of images built for size: flash)
    if constexpr (detail::kRawFixed<S>) {
      // Fixed<F> with every |r_ij| <= 4 (|raw| <= 2^30; a rotation's are <= 1): the same sums
      // as below by the range-promised kernel (fixed::dot_promised, multiply-accumulate, one
      // rounding; issue 16): each product of two entries is at most 2^60, of an entry and a
      // cofactor (|raw| <= 2^31) 2^61, three of them below 2^63 - 2^F; the values of dot3.
      std::uint32_t any = 0;
      for (int c = 0; c < 3; ++c)
        for (int i = 0; i < 3; ++i) {
          const std::int32_t x = r(i, c).raw();
          any |= static_cast<std::uint32_t>(x ^ (x >> 31));  // |x| or |x| - 1
        }
      if (any < (std::uint32_t{1} << 30)) {
        constexpr int F = S::kFracBits;
        std::uint8_t fl = 0;
        const auto raw = [&](int i, int c) { return r(i, c).raw(); };
        for (int a = 0; a < 3; ++a)
          for (int b = a; b < 3; ++b) {
            S e = S::from_raw(detail::fixed::dot_promised<F, 3>(
                0, 3, [&](int k) { return raw(k, a); }, [&](int k) { return raw(k, b); }, fl));
            if (a == b) e -= S(1);
            if (T::abs(e) > tol) return KinError::NotRigid;
          }
        const auto two = [&](std::int32_t p0, std::int32_t q0, std::int32_t p1, std::int32_t q1) {
          const std::int32_t u[2] = {p0, p1};
          const std::int32_t v[2] = {q0, q1};
          return detail::fixed::dot_promised<F, 2>(0, 2, [&](int k) { return u[k]; }, [&](int k) { return v[k]; }, fl);
        };
        const std::int32_t x[3] = {two(raw(1, 1), raw(2, 2), -raw(2, 1), raw(1, 2)),
                                   two(raw(2, 1), raw(0, 2), -raw(0, 1), raw(2, 2)),
                                   two(raw(0, 1), raw(1, 2), -raw(1, 1), raw(0, 2))};
        if (!(detail::fixed::dot_promised<F, 3>(0, 3, [&](int k) { return raw(k, 0); }, [&](int k) { return x[k]; }, fl) > 0))
          return KinError::NotRigid;
        if (!workspace.contains(base_T_tool.translation())) return KinError::OutsideWorkspace;
        return KinError::None;
      }
    }
#endif
    if constexpr (T::bounded) {
      // R^T R - I from its six distinct entries, each one fused dot product of two columns
      // (one rounding), and det R as the fused triple product c0 . (c1 x c2): half the
      // products of the dense forms and closer to the exact values (issue 16: twice a feature).
      for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) {
          S e = T::dot3(r(0, a), r(0, b), r(1, a), r(1, b), r(2, a), r(2, b));
          if (a == b) e -= S(1);
          if (T::abs(e) > tol) return KinError::NotRigid;
        }
      const S x0 = T::dot3(r(1, 1), r(2, 2), -r(2, 1), r(1, 2), S(0), S(0));
      const S x1 = T::dot3(r(2, 1), r(0, 2), -r(0, 1), r(2, 2), S(0), S(0));
      const S x2 = T::dot3(r(0, 1), r(1, 2), -r(1, 1), r(0, 2), S(0), S(0));
      if (!(T::dot3(r(0, 0), x0, r(1, 0), x1, r(2, 0), x2) > S(0))) return KinError::NotRigid;
    } else {
      const Mat3<S> e = detail::transpose3(r) * r - Mat3<S>::Identity();
      for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b)
          if (ScalarTraits<S>::abs(e(a, b)) > tol) return KinError::NotRigid;
      if (!(det3(r) > S(0))) return KinError::NotRigid;
    }
    if (!workspace.contains(base_T_tool.translation())) return KinError::OutsideWorkspace;
    return KinError::None;
  }
};

/// Compile-time description of a model (double tables; converted to S when the model is
/// built, so a fixed-point scalar converts through ScalarTraits<S>::from_double).
template <int N>
struct RobotModelTable {
  const char* name;
  DhConvention convention;
  double dh[detail::ix(N)][4];  ///< rows (a, alpha, d, theta_offset) as in DhRow
  double last_T_flange[3][4];  ///< rotation | translation after the last DH frame
  double lower[detail::ix(N)];
  double upper[detail::ix(N)];
  double velocity[detail::ix(N)];
  double acceleration[detail::ix(N)];
  double jerk[detail::ix(N)];
  double cartesian[6];  ///< v_lin, a_lin, j_lin, v_ang, a_ang, j_ang
  double workspace[8];  ///< r_min, r_max, z_min, z_max, reach, center x, y, z
  int geometry[6];      ///< shoulder, upper_arm, elbow, wrist[0..2]
  double ready[detail::ix(N)];
};

namespace detail {

/// round(x * 2^frac) to nearest even, saturated to int32, NaN -> 0: the value of
/// Fixed<frac>(x), computed from the bits of x with integer operations only (no floating-point
/// instruction or soft-float call at run time, and usable in constant expressions). This is
/// how the double model tables become Fixed constants on an FPU-less board.
constexpr std::int32_t fixed_raw_from_double_bits(double x, int frac) noexcept {
  const std::uint64_t u = std::bit_cast<std::uint64_t>(x);
  const bool neg = (u >> 63) != 0;
  const int e = static_cast<int>((u >> 52) & 0x7ffu);
  const std::uint64_t man = u & ((std::uint64_t{1} << 52) - 1);
  constexpr std::int64_t kMax = 2147483647;
  if (e == 0x7ff) {
    if (man != 0) return 0;  // NaN
    return neg ? static_cast<std::int32_t>(-kMax - 1) : static_cast<std::int32_t>(kMax);
  }
  if (e == 0) return 0;  // zero and subnormals round to 0
  const std::uint64_t m = man | (std::uint64_t{1} << 52);
  const int sh = e - 1075 + frac;  // raw = m * 2^sh
  std::int64_t mag = 0;
  if (sh >= 0) {
    if (sh > 10) return neg ? static_cast<std::int32_t>(-kMax - 1) : static_cast<std::int32_t>(kMax);
    mag = static_cast<std::int64_t>(m << sh);
  } else {
    const int rs = -sh;
    if (rs >= 54) return 0;  // |x| 2^frac < 0.5
    std::uint64_t q = m >> rs;
    const std::uint64_t rem = m & ((std::uint64_t{1} << rs) - 1);
    const std::uint64_t half = std::uint64_t{1} << (rs - 1);
    if (rem > half || (rem == half && (q & 1u) != 0)) ++q;
    mag = static_cast<std::int64_t>(q);
  }
  const std::int64_t v = neg ? -mag : mag;
  if (v > kMax) return static_cast<std::int32_t>(kMax);
  if (v < -kMax - 1) return static_cast<std::int32_t>(-kMax - 1);
  return static_cast<std::int32_t>(v);
}

/// A table value as S: ScalarTraits<S>::from_double for float / double; the integer-only
/// conversion above for bounded (fixed-point) scalars.
template <typename S>
constexpr S table_value(double x) noexcept {
  if constexpr (ScalarTraits<S>::bounded) {
    return S::from_raw(fixed_raw_from_double_bits(x, S::kFracBits));
  } else {
    return ScalarTraits<S>::from_double(x);
  }
}

}  // namespace detail

/// Per-cycle joint limits of a model as constants (see CycleLimits in limits.hpp): position
/// limits and v dt, a dt^2, j dt^3 for the control period `period` (s). constexpr: declare the
/// result `constexpr` and no double arithmetic reaches the board.
template <typename S, int N>
struct CycleLimitTable {
  S lower[detail::ix(N)];
  S upper[detail::ix(N)];
  S step[detail::ix(N)];
  S step_change[detail::ix(N)];
  S step_change2[detail::ix(N)];
};

template <typename S, int N>
constexpr CycleLimitTable<S, N> cycle_limit_table(const RobotModelTable<N>& t, double period) noexcept {
  CycleLimitTable<S, N> c{};
  for (int i = 0; i < N; ++i) {
    c.lower[i] = detail::table_value<S>(t.lower[i]);
    c.upper[i] = detail::table_value<S>(t.upper[i]);
    c.step[i] = detail::table_value<S>(t.velocity[i] * period);
    c.step_change[i] = detail::table_value<S>(t.acceleration[i] * period * period);
    c.step_change2[i] = detail::table_value<S>(t.jerk[i] * period * period * period);
  }
  return c;
}

template <typename S, int N>
CycleLimits<S, N> make_cycle_limits(const CycleLimitTable<S, N>& t) noexcept {
  CycleLimits<S, N> c;
  for (int i = 0; i < N; ++i) {
    c.lower(i) = t.lower[i];
    c.upper(i) = t.upper[i];
    c.step(i) = t.step[i];
    c.step_change(i) = t.step_change[i];
    c.step_change2(i) = t.step_change2[i];
  }
  return c;
}

/// A model table with its values already in S (the same layout as RobotModelTable): made at
/// compile time by scalar_model_table, so a board image stores the values in its own scalar
/// (half the bytes of the double table for float and Q28) and converts nothing at start.
template <typename S, int N>
struct ScalarModelTable {
  const char* name;
  DhConvention convention;
  S dh[detail::ix(N)][4];
  S last_T_flange[3][4];
  S lower[detail::ix(N)];
  S upper[detail::ix(N)];
  S velocity[detail::ix(N)];
  S acceleration[detail::ix(N)];
  S jerk[detail::ix(N)];
  S cartesian[6];
  S workspace[8];
  int geometry[6];
  S ready[detail::ix(N)];
};

/// Every value of `t` as S by detail::table_value, the conversion make_model makes: a model
/// built from the result is bit for bit the model built from `t`.
template <typename S, int N>
constexpr ScalarModelTable<S, N> scalar_model_table(const RobotModelTable<N>& t) noexcept {
  ScalarModelTable<S, N> s{t.name, t.convention, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}, {}};
  for (int i = 0; i < N; ++i) {
    for (int k = 0; k < 4; ++k) s.dh[i][k] = detail::table_value<S>(t.dh[i][k]);
    s.lower[i] = detail::table_value<S>(t.lower[i]);
    s.upper[i] = detail::table_value<S>(t.upper[i]);
    s.velocity[i] = detail::table_value<S>(t.velocity[i]);
    s.acceleration[i] = detail::table_value<S>(t.acceleration[i]);
    s.jerk[i] = detail::table_value<S>(t.jerk[i]);
    s.ready[i] = detail::table_value<S>(t.ready[i]);
  }
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 4; ++b) s.last_T_flange[a][b] = detail::table_value<S>(t.last_T_flange[a][b]);
  for (int k = 0; k < 6; ++k) s.cartesian[k] = detail::table_value<S>(t.cartesian[k]);
  for (int k = 0; k < 8; ++k) s.workspace[k] = detail::table_value<S>(t.workspace[k]);
  for (int k = 0; k < 6; ++k) s.geometry[k] = t.geometry[k];
  return s;
}

namespace detail {

/// A table entry as S: converted from double (table_value), or taken as it is from a
/// ScalarModelTable<S, N>.
template <typename S, typename V>
constexpr S model_value(V x) noexcept {
  if constexpr (std::is_same_v<V, double>) {
    return table_value<S>(x);
  } else {
    static_assert(std::is_same_v<V, S>, "a ScalarModelTable of another scalar");
    return x;
  }
}

/// make_model's body for a RobotModelTable<N> or a ScalarModelTable<S, N>.
template <typename S, int N, typename Table>
RobotModel<S, N> make_model_from(const Table& t) noexcept {
  const auto v = [](const auto& x) constexpr noexcept -> S {
    return model_value<S>(std::remove_cvref_t<decltype(x)>(x));
  };
  // From a table in S whose groups have the model's layout: copied whole (the same bytes).
  constexpr bool kCopy = std::is_same_v<Table, ScalarModelTable<S, N>> && std::is_trivially_copyable_v<S> &&
                         sizeof(DhRow<S>) == 4 * sizeof(S) && sizeof(JointLimits<S, N>) == 5 * N * sizeof(S) &&
                         sizeof(CartesianLimits<S>) == 6 * sizeof(S) && sizeof(Workspace<S>) == 8 * sizeof(S) &&
                         sizeof(JointVector<S, N>) == N * sizeof(S);
  std::array<DhRow<S>, ix(N)> rows;
  if constexpr (kCopy) {
    std::memcpy(static_cast<void*>(rows.data()), t.dh, sizeof rows);
  } else {
    for (int i = 0; i < N; ++i) {
      const auto* r = t.dh[i];
      rows[ix(i)] = DhRow<S>{v(r[0]), v(r[1]), v(r[2]), v(r[3])};
    }
  }
  Mat3<S> fr;
  Vec3<S> ft;
  for (int a = 0; a < 3; ++a) {
    for (int b = 0; b < 3; ++b) fr(a, b) = v(t.last_T_flange[a][b]);
    ft(a) = v(t.last_T_flange[a][3]);
  }
  // The chain is built in the model (no Chain temporary copied in: 576 B of stack for float).
  RobotModel<S, N> m{t.name, chain_from_dh<S, N>(rows, t.convention, SE3<S>::from_rotation_translation_unchecked(fr, ft)),
                     {}, {}, {}, {}, {}};
  if constexpr (kCopy) {
    // lower, upper, velocity, acceleration, jerk: five vectors in both, in this order.
    std::memcpy(static_cast<void*>(&m.limits), t.lower, sizeof m.limits);
    std::memcpy(static_cast<void*>(m.ready.data()), t.ready, sizeof t.ready);
    std::memcpy(static_cast<void*>(&m.cartesian), t.cartesian, sizeof t.cartesian);
    std::memcpy(static_cast<void*>(&m.workspace), t.workspace, sizeof t.workspace);
  } else {
    for (int i = 0; i < N; ++i) {
      m.limits.lower(i) = v(t.lower[i]);
      m.limits.upper(i) = v(t.upper[i]);
      m.limits.velocity(i) = v(t.velocity[i]);
      m.limits.acceleration(i) = v(t.acceleration[i]);
      m.limits.jerk(i) = v(t.jerk[i]);
      m.ready(i) = v(t.ready[i]);
    }
    m.cartesian = CartesianLimits<S>{v(t.cartesian[0]), v(t.cartesian[1]), v(t.cartesian[2]),
                                     v(t.cartesian[3]), v(t.cartesian[4]), v(t.cartesian[5])};
    m.workspace = Workspace<S>{v(t.workspace[0]), v(t.workspace[1]), v(t.workspace[2]), v(t.workspace[3]),
                               v(t.workspace[4]), Vec3<S>(v(t.workspace[5]), v(t.workspace[6]), v(t.workspace[7]))};
  }
  m.geometry.shoulder = t.geometry[0];
  m.geometry.upper_arm = t.geometry[1];
  m.geometry.elbow = t.geometry[2];
  for (int k = 0; k < 3; ++k) m.geometry.wrist[k] = t.geometry[3 + k];
  return m;
}

}  // namespace detail

/// Builds the model for S. For bounded (fixed-point) S the table values are converted by
/// integer code (detail::table_value), so no floating-point code runs on an FPU-less board;
/// note that SI rate limits above the format's range saturate there (Q28: > 8 rad/s^2, e.g.
/// every jerk limit): a fixed-point controller uses CycleLimits (cycle_limit_table) instead.
template <typename S, int N>
RobotModel<S, N> make_model(const RobotModelTable<N>& t) noexcept {
  return detail::make_model_from<S, N>(t);
}

/// The same model from a table already in S (scalar_model_table: the same values, so the
/// same model bit for bit; nothing converted at run time).
template <typename S, int N>
RobotModel<S, N> make_model(const ScalarModelTable<S, N>& t) noexcept {
  return detail::make_model_from<S, N>(t);
}

/// A generated table's values in S, made at compile time (stored in S by a board image).
template <typename S, int N, const RobotModelTable<N>& Table>
inline constexpr ScalarModelTable<S, N> scalar_table_of = scalar_model_table<S, N>(Table);

/// The model of a generated table for S, from its compile-time ScalarModelTable (the
/// generated models' `rv6s<S>()` etc.).
template <typename S, int N, const RobotModelTable<N>& Table>
RobotModel<S, N> make_model() noexcept {
  return make_model<S, N>(scalar_table_of<S, N, Table>);
}

}  // namespace lieact
