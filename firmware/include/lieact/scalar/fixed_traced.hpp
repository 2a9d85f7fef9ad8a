#pragma once
#include <lieact/config.hpp>
#include <lieact/scalar/fixed.hpp>
#include <lieact/scalar/fixed_math.hpp>
#include <lieact/scalar/fixed_traits.hpp>

#include <Eigen/Core>

#include <cstdint>

/// lieact::TracedFixed<F>: a Fixed<F> value that carries the sticky FixedStatus flags of
/// everything it was computed from (status carried with the value, no global state).
/// Every operation computes exactly the value Fixed<F> computes (same rounding and
/// saturation) and ORs the flags of its operands and of the operation itself into the result.
///
/// Use: the generic Lie code instantiated with TracedFixed<F> is the status-threading form of
/// the Fixed<F> code; the `..., FixedStatus&` members of SO3/SE3 (e.g. `SE3fx::exp(x, st)`) run
/// it and report whether any intermediate that reached the result saturated, divided by zero
/// or left a function's domain. A saturated value that only chose a branch is not traced; the
/// Lie formulas for bounded scalars do not branch on quantities that can saturate.
/// Cost: about twice the plain Fixed<F> operation (the flags travel in a second register).

namespace lieact {

template <int F>
class TracedFixed {
 public:
  using Base = Fixed<F>;
  static constexpr int kFracBits = F;

  constexpr TracedFixed() noexcept = default;
  explicit constexpr TracedFixed(double x) noexcept : v_(x) {}
  explicit constexpr TracedFixed(float x) noexcept : v_(x) {}
  explicit constexpr TracedFixed(int x) noexcept : v_(x) {}
  explicit constexpr TracedFixed(Base v, std::uint8_t flags = 0) noexcept : v_(v), flags_(flags) {}

  constexpr Base value() const noexcept { return v_; }
  constexpr std::uint8_t flags() const noexcept { return flags_; }
  constexpr FixedStatus status() const noexcept { return FixedStatus{flags_}; }
  explicit constexpr operator Base() const noexcept { return v_; }
  explicit constexpr operator double() const noexcept { return v_.to_double(); }
  constexpr double to_double() const noexcept { return v_.to_double(); }
  static constexpr TracedFixed from_raw(std::int32_t r) noexcept { return TracedFixed(Base::from_raw(r)); }
  static constexpr TracedFixed max() noexcept { return TracedFixed(Base::max()); }
  static constexpr TracedFixed lowest() noexcept { return TracedFixed(Base::lowest()); }
  static constexpr TracedFixed lsb() noexcept { return TracedFixed(Base::lsb()); }

  friend constexpr TracedFixed operator+(TracedFixed a, TracedFixed b) noexcept {
    std::uint8_t fl = static_cast<std::uint8_t>(a.flags_ | b.flags_);
    const Base r = Base::add_raw(a.v_, b.v_, fl);
    return TracedFixed(r, fl);
  }
  friend constexpr TracedFixed operator-(TracedFixed a, TracedFixed b) noexcept {
    std::uint8_t fl = static_cast<std::uint8_t>(a.flags_ | b.flags_);
    const Base r = Base::sub_raw(a.v_, b.v_, fl);
    return TracedFixed(r, fl);
  }
  friend constexpr TracedFixed operator*(TracedFixed a, TracedFixed b) noexcept {
    std::uint8_t fl = static_cast<std::uint8_t>(a.flags_ | b.flags_);
    const Base r = Base::mul_raw(a.v_, b.v_, fl);
    return TracedFixed(r, fl);
  }
  friend constexpr TracedFixed operator/(TracedFixed a, TracedFixed b) noexcept {
    std::uint8_t fl = static_cast<std::uint8_t>(a.flags_ | b.flags_);
    const Base r = Base::div_raw(a.v_, b.v_, fl);
    return TracedFixed(r, fl);
  }
  friend constexpr TracedFixed operator-(TracedFixed a) noexcept {
    FixedStatus st{a.flags_};
    const Base r = neg(a.v_, st);
    return TracedFixed(r, st.flags);
  }
  friend constexpr TracedFixed operator+(TracedFixed a) noexcept { return a; }
  constexpr TracedFixed& operator+=(TracedFixed b) noexcept { return *this = *this + b; }
  constexpr TracedFixed& operator-=(TracedFixed b) noexcept { return *this = *this - b; }
  constexpr TracedFixed& operator*=(TracedFixed b) noexcept { return *this = *this * b; }
  constexpr TracedFixed& operator/=(TracedFixed b) noexcept { return *this = *this / b; }

  /// Comparisons look at the values only.
  friend constexpr bool operator==(TracedFixed a, TracedFixed b) noexcept { return a.v_ == b.v_; }
  friend constexpr auto operator<=>(TracedFixed a, TracedFixed b) noexcept { return a.v_ <=> b.v_; }

 private:
  Base v_{};
  std::uint8_t flags_ = 0;
};

template <int F>
constexpr TracedFixed<F> abs(TracedFixed<F> a) noexcept {
  return a.value().raw() < 0 ? -a : a;
}
template <int F>
constexpr TracedFixed<F> sqrt(TracedFixed<F> x) noexcept {
  FixedStatus st{x.flags()};
  const Fixed<F> r = sqrt(x.value(), st);
  return TracedFixed<F>(r, st.flags);
}

template <int F>
struct ScalarTraits<TracedFixed<F>> {
  using Scalar = TracedFixed<F>;
  using B = ScalarTraits<Fixed<F>>;
  static constexpr bool bounded = true;
  static constexpr Scalar epsilon() noexcept { return Scalar(B::epsilon()); }
  static constexpr Scalar pi() noexcept { return Scalar(B::pi()); }
  static constexpr Scalar half_pi() noexcept { return Scalar(B::half_pi()); }
  static constexpr Scalar sqrt_epsilon() noexcept { return Scalar(B::sqrt_epsilon()); }
  static constexpr Scalar series_threshold() noexcept { return Scalar(B::series_threshold()); }

  static constexpr Scalar sqrt(Scalar x) noexcept { return lieact::sqrt(x); }
  static constexpr Scalar sin(Scalar x) noexcept { return Scalar(lieact::sin(x.value()), x.flags()); }
  static constexpr Scalar cos(Scalar x) noexcept { return Scalar(lieact::cos(x.value()), x.flags()); }
  static constexpr void sincos(Scalar x, Scalar& s, Scalar& c) noexcept {
    Fixed<F> sv;
    Fixed<F> cv;
    lieact::sincos(x.value(), sv, cv);
    s = Scalar(sv, x.flags());
    c = Scalar(cv, x.flags());
  }
  static constexpr Scalar atan2(Scalar y, Scalar x) noexcept {
    return Scalar(lieact::atan2(y.value(), x.value()), static_cast<std::uint8_t>(y.flags() | x.flags()));
  }
  static constexpr Scalar acos(Scalar x) noexcept {
    FixedStatus st{x.flags()};
    const Fixed<F> r = lieact::acos(x.value(), st);
    return Scalar(r, st.flags);
  }
  static constexpr Scalar asin(Scalar x) noexcept {
    FixedStatus st{x.flags()};
    const Fixed<F> r = lieact::asin(x.value(), st);
    return Scalar(r, st.flags);
  }
  static constexpr Scalar abs(Scalar x) noexcept { return lieact::abs(x); }
  static constexpr Scalar hypot3(Scalar x, Scalar y, Scalar z) noexcept {
    FixedStatus st{static_cast<std::uint8_t>(x.flags() | y.flags() | z.flags())};
    const Fixed<F> r = B::hypot3(x.value(), y.value(), z.value(), st);
    return Scalar(r, st.flags);
  }
  /// The value of ScalarTraits<Fixed<F>>::dot3 / dot4; flags of the operands and of the sum.
  static constexpr Scalar dot3(Scalar a0, Scalar b0, Scalar a1, Scalar b1, Scalar a2, Scalar b2) noexcept {
    std::uint8_t fl = static_cast<std::uint8_t>(a0.flags() | b0.flags() | a1.flags() | b1.flags() | a2.flags() |
                                                b2.flags());
    const Fixed<F> r = Fixed<F>::dot3_raw(a0.value(), b0.value(), a1.value(), b1.value(), a2.value(), b2.value(), fl);
    return Scalar(r, fl);
  }
  static constexpr Scalar dot4(Scalar a0, Scalar b0, Scalar a1, Scalar b1, Scalar a2, Scalar b2, Scalar a3,
                               Scalar b3) noexcept {
    std::uint8_t fl = static_cast<std::uint8_t>(a0.flags() | b0.flags() | a1.flags() | b1.flags() | a2.flags() |
                                                b2.flags() | a3.flags() | b3.flags());
    const Fixed<F> r = Fixed<F>::dot4_raw(a0.value(), b0.value(), a1.value(), b1.value(), a2.value(), b2.value(),
                                          a3.value(), b3.value(), fl);
    return Scalar(r, fl);
  }
  static constexpr bool isfinite(Scalar) noexcept { return true; }
  static constexpr double to_double(Scalar x) noexcept { return x.to_double(); }
  static constexpr Scalar from_double(double x) noexcept { return Scalar(x); }
};

namespace detail {

/// OR of the flags of every entry of a matrix of TracedFixed (into st).
template <typename Derived>
constexpr void collect_status(const Eigen::MatrixBase<Derived>& m, FixedStatus& st) noexcept {
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r) st.set(m.coeff(r, c).flags());
}

/// Entry-wise Fixed<F> -> TracedFixed<F> (flags 0) and back (value only).
template <int F, int R, int C>
Eigen::Matrix<TracedFixed<F>, R, C> traced(const Eigen::Matrix<Fixed<F>, R, C>& m) noexcept {
  Eigen::Matrix<TracedFixed<F>, R, C> out;
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) out(r, c) = TracedFixed<F>(m(r, c));
  return out;
}
template <int F, int R, int C>
Eigen::Matrix<Fixed<F>, R, C> untraced(const Eigen::Matrix<TracedFixed<F>, R, C>& m, FixedStatus& st) noexcept {
  Eigen::Matrix<Fixed<F>, R, C> out;
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) {
      out(r, c) = m(r, c).value();
      st.set(m(r, c).flags());
    }
  return out;
}

/// Other scalars are their own traced twin: identity (these make the fixed-only checked members
/// well-formed for every scalar, which compilers that instantiate constrained members of an
/// explicitly instantiated class (clang before 16) need; they are never called for float/double).
template <typename S, int R, int C>
const Eigen::Matrix<S, R, C>& traced(const Eigen::Matrix<S, R, C>& m) noexcept {
  return m;
}
template <typename S, int R, int C>
Eigen::Matrix<S, R, C> untraced(const Eigen::Matrix<S, R, C>& m, FixedStatus&) noexcept {
  return m;
}

/// The traced twin of a scalar: TracedFixed<F> for Fixed<F>; other scalars are their own.
template <typename S>
struct Traced {
  using type = S;
};
template <int F>
struct Traced<Fixed<F>> {
  using type = TracedFixed<F>;
};

}  // namespace detail

}  // namespace lieact

namespace Eigen {

template <int F>
struct NumTraits<lieact::TracedFixed<F>> : GenericNumTraits<lieact::TracedFixed<F>> {
  using Real = lieact::TracedFixed<F>;
  using NonInteger = Real;
  using Literal = Real;
  using Nested = Real;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 0,
    ReadCost = 1,
    AddCost = 1,
    MulCost = 4,  // as Fixed<F>: the same evaluation order, so the same values
  };
  static constexpr Real epsilon() noexcept { return Real::lsb(); }
  static constexpr Real dummy_precision() noexcept { return Real::from_raw(std::int32_t{1} << (F - F / 2)); }
  static constexpr Real highest() noexcept { return Real::max(); }
  static constexpr Real lowest() noexcept { return Real::lowest(); }
  static constexpr int digits() noexcept { return F; }
  static constexpr int digits10() noexcept { return (F * 30103) / 100000; }
};

}  // namespace Eigen
