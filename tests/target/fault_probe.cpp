// Fault/assert probe: `test_fault_probe <kind>` triggers one failure so the tests can check the
// board's report (kind = udf | divzero | badread | assert | eigen).
#include <lieact/board/board.hpp>
#include <lieact/config.hpp>

#include <cstring>

volatile int probe_value = 7;
volatile int probe_zero = 0;

int main() {
  char cmd[128];
  if (lieact_board_cmdline(cmd, sizeof cmd) < 0) return 1;
  if (std::strstr(cmd, "udf") != nullptr) {
    asm volatile("udf #1");
  } else if (std::strstr(cmd, "divzero") != nullptr) {
    probe_value = probe_value / probe_zero;
  } else if (std::strstr(cmd, "badread") != nullptr) {
    // Unmapped address on the MPS2 and STM32 memory maps: a precise bus fault.
    probe_value = *reinterpret_cast<volatile int*>(0xF0000000u);
  } else if (std::strstr(cmd, "assert") != nullptr) {
    LIEACT_ASSERT(probe_value == 42);
  } else if (std::strstr(cmd, "eigen") != nullptr) {
    Eigen::Matrix<float, 3, 1> v = Eigen::Matrix<float, 3, 1>::Zero();
    v(probe_value) = 1.0f;  // out of range: Eigen's index assert
    probe_value = static_cast<int>(v(0));
  }
  lieact::board::write("fault probe: nothing happened\n");
  return 1;
}
