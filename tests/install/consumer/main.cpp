// A downstream project using the installed lieact: the stable API names must be there.
#include <lieact/version.hpp>
#include <lieact/lie/se3.hpp>
#include <lieact/lie/bch.hpp>

#include <cstdio>

int main() {
  const lieact::Version v = lieact::version();
  lieact::Twist<double> x;
  x << 0.1, -0.2, 0.3, 0.5, 0.0, -1.0;
  const lieact::SE3<double> T = lieact::SE3<double>::exp(x);
  const double err = (T.log() - x).cwiseAbs().maxCoeff();
  const double bch_err = (lieact::bch(x, x) - 2.0 * x).cwiseAbs().maxCoeff();
  std::printf("lieact %d.%d.%d: exp/log round trip %.3e, bch(x, x) - 2x %.3e\n", v.major, v.minor, v.patch, err,
              bch_err);
  if (err > 1e-12 || bch_err > 1e-12) return 1;
  std::printf("consumer: ok\n");
  return 0;
}
