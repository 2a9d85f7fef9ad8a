// gen_lie_tables: writes the reference tables for the on-target Lie accuracy tests
// (tests/target/lie_target_accuracy.cpp) from the __float128 reference of
// lieact_test/reference.hpp. Boards have no type wider than double, so their expected values
// come from here, rounded once to double and printed as hex-float literals.
//
//   gen_lie_tables [OUTPUT]        (default: standard output)
//
// The output depends only on this file and the reference (fixed seed; inputs are built with
// + - * / sqrt only, so they do not depend on the host's libm), so regenerating into the build
// tree and diffing against the committed tests/target/lie_reference_tables.inc shows whether
// the committed file is fresh. Exit code 0 on success, 1 if the output cannot be written.
// Host tool.
#include <lieact_test/reference.hpp>
#include <lieact_test/test.hpp>

#include <cstdio>
#include <string>

namespace {

namespace ref = lieact::test::ref;
using ref::M4;
using ref::Quad;
using ref::V3;
using ref::V6;

Quad q(long double v) { return static_cast<Quad>(v); }

/// pi to about 1e-38: the long double nearest pi plus the long double nearest the remainder.
const Quad kPi = q(3.14159265358979323851281e0L) + q(-5.01655761266833202345e-20L);

enum class Prec { f64, f32 };  ///< the precision the inputs are rounded to

Quad round_to(Quad v, Prec p) {
  return p == Prec::f32 ? static_cast<Quad>(static_cast<float>(v))
                        : static_cast<Quad>(static_cast<double>(v));
}

std::string hex(Quad v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a", static_cast<double>(v));
  return buf;
}

struct Gen {
  lieact::test::Rng rng{0x7AB1E5u};

  Quad uniform(double lo, double hi) { return q(rng.uniform(lo, hi)); }
  /// Unit vector by rejection from the cube (no trigonometry).
  V3<Quad> axis() {
    for (;;) {
      V3<Quad> a{uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)};
      const Quad n = ref::norm3(a);
      if (n < q(0.25L) || n > q(1)) continue;
      for (Quad& e : a) e /= n;
      return a;
    }
  }
  V3<Quad> vec(double max_len) {
    V3<Quad> a = axis();
    const Quad len = uniform(0.25 * max_len, max_len);
    for (Quad& e : a) e *= len;
    return a;
  }
};

V3<Quad> scaled(const V3<Quad>& a, Quad s) { return {a[0] * s, a[1] * s, a[2] * s}; }

M4<Quad> pose(const M4<Quad>& rot, const V3<Quad>& t) {
  M4<Quad> p = rot;
  for (int i = 0; i < 3; ++i) p(i, 3) = t[i];
  return p;
}
/// The pi rotation 2 n n^T - I about the unit axis n.
M4<Quad> pi_rotation(const V3<Quad>& n) {
  M4<Quad> p = ref::eye4<Quad>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) p(r, c) = q(2) * n[r] * n[c] - (r == c ? q(1) : q(0));
  return p;
}
M4<Quad> rounded(const M4<Quad>& p, Prec pr) {
  M4<Quad> m = ref::eye4<Quad>();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = round_to(p(r, c), pr);
  return m;
}
/// Upper triangle copied to the lower one: the polar factor of a symmetric matrix is
/// symmetric, so the input then defines an exact pi rotation.
void symmetrize(M4<Quad>& m) {
  m(1, 0) = m(0, 1);
  m(2, 0) = m(0, 2);
  m(2, 1) = m(1, 2);
}

std::string rows(const M4<Quad>& m) {
  std::string s = "{";
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) s += hex(m(r, c)) + (r == 2 && c == 3 ? "}" : ", ");
  return s;
}
std::string twist(const V6<Quad>& x) {
  std::string s = "{";
  for (int i = 0; i < 6; ++i) s += hex(x[i]) + (i == 5 ? "}" : ", ");
  return s;
}
const char* flag(Prec p) { return p == Prec::f32 ? "true" : "false"; }

struct Out {
  std::string text;
  void line(const std::string& s) { text += s + "\n"; }
};

// ---- exp: x -> exp(x) ----------------------------------------------------------------------------

void exp_case(Out& o, Gen& g, const char* zone, Quad angle, Prec pr, const V3<Quad>* axis = nullptr,
              double max_v = 2.0) {
  const V3<Quad> n = axis ? *axis : g.axis();
  const V3<Quad> v = g.vec(max_v);
  V6<Quad> x;
  for (int i = 0; i < 3; ++i) {
    x[i] = round_to(angle * n[i], pr);
    x[3 + i] = round_to(v[i], pr);
  }
  const M4<Quad> t = ref::exp_se3(x);
  o.line("    {\"" + std::string(zone) + "\", " + flag(pr) + ", " + twist(x) + ",\n     " + rows(t) +
         "},");
}

// ---- log: M -> principal log of from_matrix(M) (and the other branch near pi) ------------------

void log_case(Out& o, const char* zone, const M4<Quad>& m) {
  const M4<Quad> p = ref::project(m);
  const V6<Quad> x = ref::log_se3(p);
  V6<Quad> alt = x;
  const Quad th = ref::norm3(ref::rot_part(x));
  if (th > kPi - q(1e-3L)) {
    // The same rotation about -axis by 2 pi - th; Newton from there finds its translation part.
    V6<Quad> guess = x;
    for (int i = 0; i < 3; ++i) guess[i] = -x[i] * (q(2) * kPi - th) / th;
    alt = ref::log_se3(p, &guess);
  }
  bool f32 = true;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) f32 = f32 && round_to(m(r, c), Prec::f32) == m(r, c);
  o.line("    {\"" + std::string(zone) + "\", " + (f32 ? "true" : "false") + ", " + rows(m) + ",\n     " +
         rows(p) + ",\n     " + twist(x) + ",\n     " + twist(alt) + "},");
}

void log_zone_case(Out& o, Gen& g, const char* zone, Quad angle, Prec pr, double max_t = 2.0) {
  const V3<Quad> n = g.axis();
  const M4<Quad> p = pose(ref::exp_so3(scaled(n, angle)), g.vec(max_t));
  log_case(o, zone, rounded(p, pr));
}

void log_pi_case(Out& o, const V3<Quad>& n, const V3<Quad>& t, Prec pr) {
  M4<Quad> m = rounded(pose(pi_rotation(n), t), pr);
  symmetrize(m);
  log_case(o, "pi", m);
}

void log_pi_exact(Out& o, const int (&r)[9], const V3<Quad>& t) {
  M4<Quad> m = ref::eye4<Quad>();
  for (int i = 0; i < 3; ++i) {
    for (int c = 0; c < 3; ++c) m(i, c) = q(r[3 * i + c]);
    m(i, 3) = round_to(t[i], Prec::f32);
  }
  log_case(o, "pi", m);
}

// ---- compose: A, B -> from_matrix(A) * from_matrix(B) ----------------------------------------------

void compose_case(Out& o, Gen& g, const char* zone, Quad angle, Prec pr, bool exact_pi = false) {
  const M4<Quad> a = rounded(pose(ref::exp_so3(scaled(g.axis(), g.uniform(0.1, 3.1))), g.vec(1.0)), pr);
  const M4<Quad> pa = ref::project(a);
  const M4<Quad> rz = exact_pi ? pi_rotation(g.axis()) : ref::exp_so3(scaled(g.axis(), angle));
  M4<Quad> b = rounded(ref::compose(ref::inverse(pa), pose(rz, g.vec(1.0))), pr);
  if (angle == q(0) && !exact_pi)
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) b(r, c) = a(c, r);
  const M4<Quad> ab = ref::compose(pa, ref::project(b));
  o.line("    {\"" + std::string(zone) + "\", " + flag(pr) + ", " + rows(a) + ",\n     " + rows(b) +
         ",\n     " + rows(ab) + "},");
}

std::string generate() {
  Gen g;
  Out o;
  o.line("// Generated by tests/target/gen_lie_tables.cpp from the __float128 reference in");
  o.line("// tests/support/include/lieact_test/reference.hpp. Do not edit: regenerate with");
  o.line("//   gen_lie_tables tests/target/lie_reference_tables.inc");
  o.line("// Matrices are rows 0..2 of a 4x4 homogeneous matrix (row-major 3x4); twists are (w, v).");
  o.line("// float_exact: every input is a float, so the case also checks the float core exactly.");
  o.line("");
  o.line("namespace lieact::test::tables {");
  o.line("");
  o.line("/// exp: T = exp(x), correctly rounded.");
  o.line("struct ExpCase {");
  o.line("  const char* zone;");
  o.line("  bool float_exact;");
  o.line("  double x[6];");
  o.line("  double T[12];");
  o.line("};");
  o.line("");
  o.line("/// log: M is the input of from_matrix, P the rigid motion it defines (polar factor, last");
  o.line("/// column), x its principal log. Within 1e-3 of pi, x_alt is the same motion seen from the");
  o.line("/// other side of pi (rotation about -axis by 2 pi - |w|); elsewhere x_alt = x.");
  o.line("struct LogCase {");
  o.line("  const char* zone;");
  o.line("  bool float_exact;");
  o.line("  double M[12];");
  o.line("  double P[12];");
  o.line("  double x[6];");
  o.line("  double x_alt[6];");
  o.line("};");
  o.line("");
  o.line("/// compose: AB = from_matrix(A) * from_matrix(B), the product's rotation angle in `zone`.");
  o.line("struct ComposeCase {");
  o.line("  const char* zone;");
  o.line("  bool float_exact;");
  o.line("  double A[12];");
  o.line("  double B[12];");
  o.line("  double AB[12];");
  o.line("};");
  o.line("");

  o.line("inline constexpr ExpCase kExpCases[] = {");
  {
    const V3<Quad> ex{q(1), q(0), q(0)}, ey{q(0), q(1), q(0)};
    exp_case(o, g, "zero", q(0), Prec::f32);
    exp_case(o, g, "zero", q(0), Prec::f64);
    exp_case(o, g, "small", q(1e-9L), Prec::f64);
    exp_case(o, g, "small", q(1e-6L), Prec::f32);
    exp_case(o, g, "small", q(3.7e-5L), Prec::f64);
    exp_case(o, g, "small", q(1e-3L), Prec::f32);
    exp_case(o, g, "generic", q(0.25L), Prec::f32);
    exp_case(o, g, "generic", q(1.3L), Prec::f64);
    exp_case(o, g, "generic", q(2.6L), Prec::f64);
    exp_case(o, g, "generic", q(3.0L), Prec::f32);
    exp_case(o, g, "near_pi", kPi - q(1e-6L), Prec::f64);
    exp_case(o, g, "near_pi", kPi - q(1e-9L), Prec::f64);
    exp_case(o, g, "near_pi", kPi - q(1e-12L), Prec::f64);
    exp_case(o, g, "near_pi", kPi - q(1e-6L), Prec::f32);
    exp_case(o, g, "pi", kPi, Prec::f64, &ex);
    exp_case(o, g, "pi", kPi, Prec::f64);
    exp_case(o, g, "pi", kPi, Prec::f32, &ey);
    exp_case(o, g, "pi", kPi, Prec::f32);
  }
  o.line("};");
  o.line("");

  o.line("inline constexpr LogCase kLogCases[] = {");
  {
    log_zone_case(o, g, "zero", q(0), Prec::f32);
    log_zone_case(o, g, "zero", q(0), Prec::f64);
    log_zone_case(o, g, "small", q(1e-9L), Prec::f64);
    log_zone_case(o, g, "small", q(1e-6L), Prec::f64);
    log_zone_case(o, g, "small", q(1e-4L), Prec::f32);
    log_zone_case(o, g, "small", q(1e-3L), Prec::f64);
    log_zone_case(o, g, "generic", q(0.5L), Prec::f32);
    log_zone_case(o, g, "generic", q(2.0L), Prec::f64);
    log_zone_case(o, g, "generic", q(3.1L), Prec::f64);
    log_zone_case(o, g, "near_pi", kPi - q(1e-6L), Prec::f64);
    log_zone_case(o, g, "near_pi", kPi - q(1e-8L), Prec::f64);
    log_zone_case(o, g, "near_pi", kPi - q(1e-11L), Prec::f64);
    log_zone_case(o, g, "near_pi", kPi - q(1e-6L), Prec::f32);
    // Exactly representable pi rotations: about e_x, about (1, 1, 0)/sqrt 2 and, without
    // translation, about (0, 1, -1)/sqrt 2.
    log_pi_exact(o, {1, 0, 0, 0, -1, 0, 0, 0, -1}, g.vec(2.0));
    log_pi_exact(o, {0, 1, 0, 1, 0, 0, 0, 0, -1}, g.vec(2.0));
    log_pi_exact(o, {-1, 0, 0, 0, 0, -1, 0, -1, 0}, {q(0), q(0), q(0)});
    log_pi_case(o, g.axis(), g.vec(2.0), Prec::f64);                // conjugated pi rotations
    log_pi_case(o, g.axis(), g.vec(2.0), Prec::f64);
    log_pi_case(o, g.axis(), g.vec(2.0), Prec::f32);
  }
  o.line("};");
  o.line("");

  o.line("inline constexpr ComposeCase kComposeCases[] = {");
  {
    compose_case(o, g, "zero", q(0), Prec::f64);
    compose_case(o, g, "zero", q(0), Prec::f32);
    compose_case(o, g, "small", q(1e-8L), Prec::f64);
    compose_case(o, g, "small", q(1e-4L), Prec::f32);
    compose_case(o, g, "generic", q(1.1L), Prec::f64);
    compose_case(o, g, "generic", q(2.9L), Prec::f32);
    compose_case(o, g, "near_pi", kPi - q(1e-7L), Prec::f64);
    compose_case(o, g, "near_pi", kPi - q(1e-6L), Prec::f32);
    compose_case(o, g, "pi", kPi, Prec::f64, true);
    compose_case(o, g, "pi", kPi, Prec::f32, true);
  }
  o.line("};");
  o.line("");
  o.line("}  // namespace lieact::test::tables");
  return o.text;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string text = generate();
  if (argc < 2) {
    std::fputs(text.c_str(), stdout);
    return 0;
  }
  std::FILE* f = std::fopen(argv[1], "w");
  if (f == nullptr || std::fputs(text.c_str(), f) < 0 || std::fclose(f) != 0) {
    std::fprintf(stderr, "gen_lie_tables: cannot write %s\n", argv[1]);
    return 1;
  }
  return 0;
}
