// Accuracy harness: the core's SO(3)/SE(3) operations against the extended-precision reference
// of lieact_test/reference.hpp, zone by zone (see the declarations there). Host only.
#include <lieact_test/reference.hpp>
#include <lieact_test/test.hpp>

#include <lieact/lie/bch.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/so3.hpp>

#include <cmath>
#include <limits>

namespace lieact::test::accuracy {

namespace {

using ref::Ext;
using ref::M4;
using ref::V3;
using ref::V6;

constexpr Ext kPi = 3.141592653589793238462643383279502884L;

// ---- the core, as called by every case (one place to follow API changes) -------------------

template <class S>
Mat3<S> core_so3_exp(const Vec3<S>& w) {
  return SO3<S>::exp(w).matrix();
}
template <class S>
Vec3<S> core_so3_log(const Mat3<S>& m) {
  return SO3<S>::from_matrix(m).log();
}
template <class S>
Mat4<S> core_se3_exp(const Twist<S>& x) {
  return SE3<S>::exp(x).matrix();
}
template <class S>
Twist<S> core_se3_log(const Mat4<S>& m) {
  return SE3<S>::from_matrix(m).log();
}
template <class S>
Mat4<S> core_compose(const Mat4<S>& a, const Mat4<S>& b) {
  return (SE3<S>::from_matrix(a) * SE3<S>::from_matrix(b)).matrix();
}
template <class S>
Twist<S> core_bch(const Twist<S>& a, const Twist<S>& b) {
  return bch(a, b);
}
template <class S>
Mat4<S> core_round_trip(const Mat4<S>& m) {
  return SE3<S>::exp(SE3<S>::from_matrix(m).log()).matrix();
}

// ---- sampling --------------------------------------------------------------------------------

template <class S>
constexpr Ext eps_of() {
  return static_cast<Ext>(std::numeric_limits<S>::epsilon());
}

struct Sampler {
  Rng rng;
  explicit Sampler(std::uint64_t s) : rng(s) {}

  V3<Ext> axis() {
    const double z = rng.uniform(-1.0, 1.0);
    const double phi = rng.uniform(0.0, 6.283185307179586);
    const double r = std::sqrt(1.0 - z * z);
    V3<Ext> n{static_cast<Ext>(r * std::cos(phi)), static_cast<Ext>(r * std::sin(phi)),
              static_cast<Ext>(z)};
    const Ext l = ref::norm3(n);
    for (Ext& e : n) e /= l;
    return n;
  }
  /// Axes whose pi rotations are exactly representable ({e_i} and (e_i +- e_j)/sqrt 2), or random.
  V3<Ext> pi_axis() {
    const std::uint32_t k = rng.below(8);
    if (k >= 3) return axis();
    V3<Ext> n{0.0L, 0.0L, 0.0L};
    const int i = static_cast<int>(rng.below(3));
    if (k == 0) {
      n[i] = rng.below(2) ? 1.0L : -1.0L;
    } else {
      const int j = (i + 1) % 3;
      const Ext h = 0.7071067811865475244008443621048490393L;
      n[i] = h;
      n[j] = rng.below(2) ? h : -h;
    }
    return n;
  }
  Ext angle(Zone z) {
    switch (z) {
      case Zone::zero:
        return 0.0L;
      case Zone::small:
        return static_cast<Ext>(std::pow(10.0, rng.uniform(-9.0, -3.0)));
      case Zone::generic:
        return static_cast<Ext>(rng.uniform(1e-3, 3.141592653589793 - 1e-3));
      case Zone::near_pi: {
        const Ext d = rng.below(2) ? static_cast<Ext>(std::pow(10.0, rng.uniform(-16.0, -6.0)))
                                   : static_cast<Ext>(rng.uniform(0.0, 1e-6));
        return kPi - d;
      }
      default:
        return kPi;
    }
  }
  /// Random direction, length 0, `max` or uniform in between.
  V3<Ext> vec(double max) {
    const std::uint32_t k = rng.below(16);
    const double len = k == 0 ? 0.0 : (k == 1 ? max : rng.uniform(0.0, max));
    V3<Ext> d = axis();
    for (Ext& e : d) e *= static_cast<Ext>(len);
    return d;
  }
};

template <class S>
S rnd(Ext v) {
  return static_cast<S>(v);
}

/// Rounds the rows 0..2 of an extended pose to S (the matrix handed to from_matrix).
template <class S>
Mat4<S> round_pose(const M4<Ext>& p) {
  Mat4<S> m = Mat4<S>::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = rnd<S>(p(r, c));
  return m;
}
template <class S>
M4<Ext> to_ext(const Mat4<S>& m) {
  return ref::from_rows<Ext>(m, true);
}
template <class S>
M4<Ext> to_ext(const Mat3<S>& m) {
  return ref::from_rows<Ext>(m, false);
}
template <class S>
V6<Ext> to_ext(const Twist<S>& x) {
  V6<Ext> y;
  for (int i = 0; i < 6; ++i) y[i] = static_cast<Ext>(x(i));
  return y;
}

/// The exact pi rotation 2 n n^T - I (n unit in Ext).
M4<Ext> pi_rotation(const V3<Ext>& n) {
  M4<Ext> p = ref::eye4<Ext>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p(r, c) = 2.0L * n[r] * n[c] - (r == c ? 1.0L : 0.0L);
  return p;
}

/// A rotation (as a pose with zero translation) whose angle lies in zone z.
M4<Ext> zone_rotation(Sampler& sm, Zone z) {
  if (z == Zone::pi) return pi_rotation(sm.pi_axis());
  const Ext th = sm.angle(z);
  const V3<Ext> n = sm.axis();
  return ref::exp_so3<Ext>({th * n[0], th * n[1], th * n[2]});
}

/// Copies the strict upper triangle of the rotation block onto the lower one: the orthogonal
/// polar factor of a symmetric matrix is symmetric, so a symmetric near-pi-rotation matrix
/// defines an exact pi rotation.
template <class S>
void symmetrize(Mat4<S>& m) {
  m(1, 0) = m(0, 1);
  m(2, 0) = m(0, 2);
  m(2, 1) = m(1, 2);
}

struct CaseResult {
  Ext rot = 0.0L;
  Ext trans = 0.0L;
  Ext tscale = 1.0L;  ///< |t| used for the float tolerance
  bool branch_bad = false;
  int n_inputs = 0;
  double inputs[24] = {};
};

template <class Derived>
void record(CaseResult& cr, const Eigen::MatrixBase<Derived>& m, int rows, int cols) {
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) cr.inputs[cr.n_inputs++] = static_cast<double>(m(r, c));
}

template <class Derived>
bool finite(const Eigen::MatrixBase<Derived>& m) {
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      if (!std::isfinite(static_cast<double>(m(r, c)))) return false;
  return true;
}

void set_inf(CaseResult& cr) {
  cr.rot = std::numeric_limits<Ext>::infinity();
  cr.trans = std::numeric_limits<Ext>::infinity();
}

void add_pose_error(CaseResult& cr, const M4<Ext>& p_ref, const M4<Ext>& p) {
  const ref::PoseError<Ext> e = ref::group_error(p_ref, p);
  cr.rot = ref::max_(cr.rot, e.rot);
  cr.trans = ref::max_(cr.trans, e.trans);
}

/// Error of a twist result x (core) for the motion p_ref whose principal log is x_ref.
template <class S>
void add_twist_error(CaseResult& cr, const M4<Ext>& p_ref, const V6<Ext>& x_ref,
                     const V6<Ext>& x) {
  add_pose_error(cr, p_ref, ref::exp_se3(x));
  // Direct comparison only where the branch is unambiguous at S's resolution: a log on the
  // other side of pi is a rotation 2 (pi - th) away, which the group measure above already
  // reports once it exceeds the tolerance.
  const Ext margin = sizeof(S) >= sizeof(double) ? 1e-9L : 1e-4L;
  const Ext th_ref = ref::norm3(ref::rot_part(x_ref));
  if (th_ref < kPi - margin) {
    V3<Ext> dw, dv;
    for (int i = 0; i < 3; ++i) {
      dw[i] = x[i] - x_ref[i];
      dv[i] = x[3 + i] - x_ref[3 + i];
    }
    cr.rot = ref::max_(cr.rot, ref::norm3(dw));
    cr.trans = ref::max_(cr.trans, ref::norm3(dv));
  }
  const Ext th = ref::norm3(ref::rot_part(x));
  if (th > kPi * (1.0L + 8.0L * eps_of<S>())) cr.branch_bad = true;
}

// ---- one case per op ---------------------------------------------------------------------------

template <class S>
CaseResult case_exp(Sampler& sm, Zone z, bool se3) {
  CaseResult cr;
  const Ext th = z == Zone::zero ? 0.0L : sm.angle(z);
  const V3<Ext> n = z == Zone::pi ? sm.pi_axis() : sm.axis();
  const V3<Ext> v = se3 ? sm.vec(2.0) : V3<Ext>{0.0L, 0.0L, 0.0L};
  Twist<S> x;
  for (int i = 0; i < 3; ++i) {
    x(i) = rnd<S>(th * n[i]);
    x(3 + i) = rnd<S>(v[i]);
  }
  const V6<Ext> xe = to_ext(x);
  const M4<Ext> p_ref = ref::exp_se3(xe);
  M4<Ext> p;
  if (se3) {
    record(cr, x, 6, 1);
    const Mat4<S> m = core_se3_exp(x);
    if (!finite(m)) {
      set_inf(cr);
      return cr;
    }
    p = to_ext(m);
  } else {
    const Vec3<S> w = x.template head<3>();
    record(cr, w, 3, 1);
    const Mat3<S> m = core_so3_exp(w);
    if (!finite(m)) {
      set_inf(cr);
      return cr;
    }
    p = to_ext(m);
  }
  add_pose_error(cr, p_ref, p);
  cr.tscale = ref::max_(ref::norm3(ref::translation(p_ref)), ref::norm3(ref::trans_part(xe)));
  return cr;
}

/// The pose handed to log: an S matrix (exact pi rotations symmetrised) and its extended
/// interpretation (polar projection, as from_matrix defines it).
template <class S>
void log_input(Sampler& sm, Zone z, bool se3, Mat4<S>& m, M4<Ext>& p) {
  M4<Ext> p0 = zone_rotation(sm, z);
  if (se3) {
    const V3<Ext> t = sm.vec(2.0);
    for (int i = 0; i < 3; ++i) p0(i, 3) = t[i];
  }
  m = round_pose<S>(p0);
  if (z == Zone::pi) symmetrize(m);
  if (z == Zone::zero) m.template topLeftCorner<3, 3>().setIdentity();
  p = ref::project(to_ext(m));
}

template <class S>
CaseResult case_log(Sampler& sm, Zone z, bool se3) {
  CaseResult cr;
  Mat4<S> m;
  M4<Ext> p;
  log_input<S>(sm, z, se3, m, p);
  const V6<Ext> x_ref = ref::log_se3(p);
  V6<Ext> x;
  if (se3) {
    record(cr, m, 3, 4);
    const Twist<S> xc = core_se3_log(m);
    if (!finite(xc)) {
      set_inf(cr);
      return cr;
    }
    x = to_ext(xc);
  } else {
    const Mat3<S> r = m.template topLeftCorner<3, 3>();
    record(cr, r, 3, 3);
    const Vec3<S> w = core_so3_log(r);
    if (!finite(w)) {
      set_inf(cr);
      return cr;
    }
    x = V6<Ext>{static_cast<Ext>(w(0)), static_cast<Ext>(w(1)), static_cast<Ext>(w(2)),
                0.0L, 0.0L, 0.0L};
  }
  add_twist_error<S>(cr, p, x_ref, x);
  cr.tscale = ref::norm3(ref::translation(p));
  return cr;
}

template <class S>
CaseResult case_round_trip(Sampler& sm, Zone z) {
  CaseResult cr;
  Mat4<S> m;
  M4<Ext> p;
  log_input<S>(sm, z, true, m, p);
  record(cr, m, 3, 4);
  const Mat4<S> mc = core_round_trip(m);
  if (!finite(mc)) {
    set_inf(cr);
    return cr;
  }
  add_pose_error(cr, p, to_ext(mc));
  cr.tscale = ref::norm3(ref::translation(p));
  return cr;
}

/// T1 generic, T2 = T1^-1 Tz with Tz in zone z (zone zero: rotation blocks exactly transposed).
template <class S>
CaseResult case_compose(Sampler& sm, Zone z) {
  CaseResult cr;
  const Ext th1 = static_cast<Ext>(sm.rng.uniform(0.0, 3.141592653589793));
  const V3<Ext> n1 = sm.axis();
  M4<Ext> q1 = ref::exp_so3<Ext>({th1 * n1[0], th1 * n1[1], th1 * n1[2]});
  const V3<Ext> t1 = sm.vec(1.0);
  for (int i = 0; i < 3; ++i) q1(i, 3) = t1[i];
  const Mat4<S> m1 = round_pose<S>(q1);
  const M4<Ext> p1 = ref::project(to_ext(m1));
  M4<Ext> tz = zone_rotation(sm, z);
  const V3<Ext> t = sm.vec(1.0);
  for (int i = 0; i < 3; ++i) tz(i, 3) = t[i];
  Mat4<S> m2 = round_pose<S>(ref::compose(ref::inverse(p1), tz));
  if (z == Zone::zero) m2.template topLeftCorner<3, 3>() = m1.template topLeftCorner<3, 3>().transpose();
  const M4<Ext> p2 = ref::project(to_ext(m2));
  record(cr, m1, 3, 4);
  record(cr, m2, 3, 4);
  const M4<Ext> p12 = ref::compose(p1, p2);
  const Mat4<S> mc = core_compose(m1, m2);
  if (!finite(mc)) {
    set_inf(cr);
    return cr;
  }
  add_pose_error(cr, p12, to_ext(mc));
  cr.tscale = ref::max_(ref::max_(ref::norm3(ref::translation(p1)), ref::norm3(ref::translation(p2))),
                        ref::norm3(ref::translation(p12)));
  return cr;
}

/// a generic, b = log(exp(a)^-1 exp(z)) with z in zone z (zone zero: b = -a exactly).
template <class S>
CaseResult case_bch(Sampler& sm, Zone z) {
  CaseResult cr;
  const Ext tha = static_cast<Ext>(sm.rng.uniform(0.0, 3.141592653589793));
  const V3<Ext> na = sm.axis();
  const V3<Ext> va = sm.vec(1.0);
  Twist<S> a, b;
  for (int i = 0; i < 3; ++i) {
    a(i) = rnd<S>(tha * na[i]);
    a(3 + i) = rnd<S>(va[i]);
  }
  const V6<Ext> ae = to_ext(a);
  if (z == Zone::zero) {
    b = -a;
  } else {
    M4<Ext> tz = zone_rotation(sm, z);
    const V3<Ext> vz = sm.vec(1.0);
    for (int i = 0; i < 3; ++i) tz(i, 3) = vz[i];
    const V6<Ext> na_e{-ae[0], -ae[1], -ae[2], -ae[3], -ae[4], -ae[5]};
    const V6<Ext> be = ref::log_se3(ref::compose(ref::exp_se3(na_e), tz));
    for (int i = 0; i < 6; ++i) b(i) = rnd<S>(be[i]);
  }
  const V6<Ext> bee = to_ext(b);
  record(cr, a, 6, 1);
  record(cr, b, 6, 1);
  const M4<Ext> p = ref::compose(ref::exp_se3(ae), ref::exp_se3(bee));
  const V6<Ext> x_ref = ref::log_se3(p);
  const Twist<S> xc = core_bch(a, b);
  if (!finite(xc)) {
    set_inf(cr);
    return cr;
  }
  add_twist_error<S>(cr, p, x_ref, to_ext(xc));
  cr.tscale = ref::max_(ref::max_(ref::norm3(ref::trans_part(ae)), ref::norm3(ref::trans_part(bee))),
                        ref::norm3(ref::trans_part(x_ref)));
  return cr;
}

template <class S>
CaseResult run_case(Op op, Sampler& sm, Zone z) {
  switch (op) {
    case Op::so3_exp:
      return case_exp<S>(sm, z, false);
    case Op::se3_exp:
      return case_exp<S>(sm, z, true);
    case Op::so3_log:
      return case_log<S>(sm, z, false);
    case Op::se3_log:
      return case_log<S>(sm, z, true);
    case Op::compose:
      return case_compose<S>(sm, z);
    case Op::bch:
      return case_bch<S>(sm, z);
    default:
      return case_round_trip<S>(sm, z);
  }
}

template <class S>
Cell measure_s(Op op, Scalar s, Zone z, int n, std::uint64_t seed) {
  Cell cell;
  const double tol = tolerance(s);
  const std::uint64_t cell_salt = (static_cast<std::uint64_t>(op) << 16) ^
                                  (static_cast<std::uint64_t>(s) << 8) ^
                                  static_cast<std::uint64_t>(z);
  bool worst_is_branch = false;
  for (int i = 0; i < n; ++i) {
    Sampler sm(seed ^ ((cell_salt * 0x100000001B3ull + static_cast<std::uint64_t>(i)) *
                       0x9E3779B97F4A7C15ull));
    const CaseResult cr = run_case<S>(op, sm, z);
    const double scale = s == Scalar::f64 ? 1.0 : std::fmax(1.0, static_cast<double>(cr.tscale));
    const double rot = static_cast<double>(cr.rot);
    const double trans = static_cast<double>(cr.trans);
    double e = std::fmax(rot, trans / scale);
    if (std::isnan(rot) || std::isnan(trans)) e = std::numeric_limits<double>::infinity();
    ++cell.cases;
    cell.max_rot = std::fmax(cell.max_rot, rot);
    cell.max_trans = std::fmax(cell.max_trans, trans);
    if (cr.branch_bad) ++cell.branch_violations;
    // The reported case: the first branch violation if any, else the largest error.
    const bool take =
        cell.worst_case < 0 || (!worst_is_branch && (cr.branch_bad || e > cell.max_err));
    cell.max_err = std::fmax(cell.max_err, e);
    if (take) {
      worst_is_branch = cr.branch_bad;
      cell.worst_case = i;
      cell.n_inputs = cr.n_inputs;
      for (int k = 0; k < cr.n_inputs; ++k) cell.worst_input[k] = cr.inputs[k];
    }
  }
  cell.pass = cell.max_err <= tol && cell.branch_violations == 0;
  return cell;
}

}  // namespace

const char* name(Op op) noexcept {
  switch (op) {
    case Op::so3_exp: return "SO3 exp";
    case Op::so3_log: return "SO3 log";
    case Op::se3_exp: return "SE3 exp";
    case Op::se3_log: return "SE3 log";
    case Op::compose: return "compose";
    case Op::bch: return "bch";
    case Op::exp_log_round_trip: return "exp(log T)";
    default: return "?";
  }
}
const char* name(Zone z) noexcept {
  switch (z) {
    case Zone::zero: return "zero";
    case Zone::small: return "small";
    case Zone::generic: return "generic";
    case Zone::near_pi: return "near_pi";
    case Zone::pi: return "pi";
    default: return "?";
  }
}
const char* heading(Zone z) noexcept {
  switch (z) {
    case Zone::zero: return "0";
    case Zone::small: return "[1e-9, 1e-3]";
    case Zone::generic: return "(1e-3, pi-1e-3)";
    case Zone::near_pi: return "[pi-1e-6, pi)";
    case Zone::pi: return "pi";
    default: return "?";
  }
}
const char* name(Scalar s) noexcept { return s == Scalar::f64 ? "double" : "float"; }

double tolerance(Scalar s) noexcept { return s == Scalar::f64 ? 1e-13 : 2e-6; }

const char* input_layout(Op op) noexcept {
  switch (op) {
    case Op::so3_exp: return "w (3)";
    case Op::se3_exp: return "x = (w, v) (6)";
    case Op::so3_log: return "R rows (3x3), passed to SO3::from_matrix";
    case Op::se3_log:
    case Op::exp_log_round_trip: return "M rows 0..2 (3x4), passed to SE3::from_matrix";
    case Op::compose: return "M1 rows 0..2 (3x4), M2 rows 0..2 (3x4), from_matrix(M1) * from_matrix(M2)";
    case Op::bch: return "a = (w, v) (6), b = (w, v) (6)";
    default: return "?";
  }
}

Cell measure(Op op, Scalar s, Zone z, int n, std::uint64_t seed) noexcept {
  return s == Scalar::f64 ? measure_s<double>(op, s, z, n, seed) : measure_s<float>(op, s, z, n, seed);
}

}  // namespace lieact::test::accuracy
