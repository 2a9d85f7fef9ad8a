#pragma once
/// Scripted scenarios for the streaming tool: what to send when (host time after the start),
/// from a text file or built in.
///
/// File format, one step per line, '#' starts a comment, times in ms after the start:
///   <t_ms> feature  <px> <py> <pz> [<wx> <wy> <wz> <vx> <vy> <vz>] [age=<ms>] [span=<ms>]
///        an se(3) feature: p = pose with identity rotation at (px, py, pz) m, s = increment
///        (w rad, v m; default 0); time span [now - age - span, now - age] in controller time
///        (age < 0: a span in the future)
///   <t_ms> target   <px> <py> <pz>       absolute target command (identity rotation)
///   <t_ms> relative <wx> <wy> <wz> <vx> <vy> <vz>   relative target command, base frame
///   <t_ms> stop | reset                   commands
///   <t_ms> gripper <width_m> <speed_m/s> <force_N>   gripper command (force > 0: grip)
///   <t_ms> sync                           one clock-offset request
///   <t_ms> bad_crc | truncated | wrong_version | bad_length | garbage | bad_cobs
///        malformed input: a valid feature frame with its CRC broken, its last bytes cut, its
///        version byte 2, its length field off; random bytes; a COBS block that runs past the
///        delimiter
/// Built-in scenarios: move (a target that moves, jumps and reverses), workspace (targets
/// outside the workspace), stale (stale and future features), malformed, all (everything in
/// sequence, with stop and reset at the end).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <lieact/activation/time.hpp>

namespace lieact::host::stream {

enum class StepKind {
  Feature,
  AbsoluteTarget,
  RelativeTarget,
  Stop,
  Reset,
  ClockSync,
  BadCrc,
  Truncated,
  WrongVersion,
  BadLength,
  Garbage,
  BadCobs,
  Gripper,
  Heartbeat,
};

const char* to_string(StepKind k);
/// True for the kinds that are malformed on purpose (the controller must reject and count them).
bool is_malformed(StepKind k);

struct Step {
  TimeNs at = 0;  ///< host ns after the scenario start
  StepKind kind = StepKind::Feature;
  double p[3] = {0, 0, 0};         ///< position (m): feature context or absolute target
  double q[4] = {1, 0, 0, 0};      ///< orientation (w, x, y, z) of that pose; identity by default
  double gripper[3] = {0, 0, 0};   ///< gripper command: width (m), speed (m/s), force (N)
  double s[6] = {0, 0, 0, 0, 0, 0};  ///< (w rad, v m): feature increment or relative target
  TimeNs age = 0;                  ///< feature: how old its end is when sent (ns; < 0: future)
  TimeNs span = 0;                 ///< feature: begin = end - span
  std::string label;               ///< what the step is meant to exercise (CSV, reports)
};

struct Scenario {
  std::string name;
  std::vector<Step> steps;  ///< sorted by `at`
  TimeNs duration() const { return steps.empty() ? 0 : steps.back().at; }
};

/// Parses the text format; throws std::runtime_error naming the line on bad input.
/// The whole token as a finite number, or nothing (empty, leading white space, trailing
/// characters, NaN or infinite, out of double's range): the one number reader of the scenario files and of the
/// tools' options, so every one of them refuses the same inputs.
std::optional<double> parse_number(const std::string& tok) noexcept;
/// The whole token as an unsigned 64-bit integer, or nothing (empty, a sign, white space,
/// trailing characters, out of range).
std::optional<std::uint64_t> parse_unsigned(const std::string& tok) noexcept;

Scenario parse_scenario(const std::string& text, const std::string& name = "file");
Scenario load_scenario_file(const std::string& path);

/// Built-in scenarios; rate_hz = feature rate of the moving target. Throws on unknown names.
Scenario builtin_scenario(const std::string& name, double rate_hz = 100.0);
std::vector<std::string> builtin_scenario_names();

}  // namespace lieact::host::stream
