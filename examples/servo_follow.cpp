/// A UR5 whose tool follows a moving Cartesian target through the Cartesian servo
/// (docs/control.md, "The Cartesian servo"): the target circles for 4 s, then stands still;
/// the program prints the result and exits 0 when the servo reached the final target.
/// Built and run as the CTest test example_servo_follow.
#include <lieact/control/servo.hpp>
#include <lieact/kinematics/models/ur5.hpp>

#include <cmath>
#include <cstdio>

int main() {
  using namespace lieact;
  using Servo = control::CartesianServo<double, 6>;
  Servo servo(Servo::Config::for_model(models::ur5<double>(), 4000000));  // 250 Hz, the UR5's own limits
  const SE3d start = servo.command_pose();
  control::ServoInput<double> in;
  control::ServoOutput<double, 6> out;
  for (int k = 0; k < 2000; ++k) {
    const double t = 0.004 * (k < 1000 ? k : 1000);  // s; the target stops at 4 s
    const double v = k < 1000 ? 0.1 : 0.0;           // m/s along the circle
    in.target = SE3d(start.rotation(), Vec3<double>(start.translation() + Vec3<double>(0.1 * std::sin(t), 0.1 - 0.1 * std::cos(t), 0.0)));
    in.target_twist << 0.0, 0.0, 0.0, v * std::cos(t), v * std::sin(t), 0.0;  // (w, v): a pure translation
    servo.update(in, out);  // out.q: the joint command to send to the arm this period
  }
  std::printf("servo: %s, q = [%.4f %.4f %.4f %.4f %.4f %.4f] rad\n", control::to_string(out.result), out.q(0),
              out.q(1), out.q(2), out.q(3), out.q(4), out.q(5));
  return out.result == control::ServoResult::Reached ? 0 : 1;
}
