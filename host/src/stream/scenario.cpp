// Scenarios of the host streaming library (include/lieact/host/stream/scenario.hpp).
#include <lieact/host/stream/scenario.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace lieact::host::stream {
namespace {

constexpr TimeNs kMs = 1'000'000;

struct KindName {
  StepKind kind;
  const char* name;
};
constexpr KindName kKinds[] = {
    {StepKind::Feature, "feature"},        {StepKind::AbsoluteTarget, "target"},
    {StepKind::RelativeTarget, "relative"}, {StepKind::Stop, "stop"},
    {StepKind::Reset, "reset"},            {StepKind::ClockSync, "sync"},
    {StepKind::BadCrc, "bad_crc"},         {StepKind::Truncated, "truncated"},
    {StepKind::WrongVersion, "wrong_version"}, {StepKind::BadLength, "bad_length"},
    {StepKind::Garbage, "garbage"},        {StepKind::BadCobs, "bad_cobs"},
    {StepKind::Gripper, "gripper"},        {StepKind::Heartbeat, "heartbeat"},
};

TimeNs ms_to_ns(double ms) { return static_cast<TimeNs>(std::llround(ms * 1e6)); }

/// A number token of a scenario line, or an error naming the file and the line.
double number(const std::string& tok, const std::string& where, const char* what) {
  const std::optional<double> v = parse_number(tok);
  if (!v) throw std::runtime_error(where + ": bad number '" + tok + "' (" + what + ")");
  return *v;
}

/// A time in ms of a scenario line as ns: |t| at most kScenarioMaxMs (about 1.2 days; far
/// inside int64 ns), else an error naming the file and the line.
constexpr double kScenarioMaxMs = 1e8;
TimeNs ms_field(const std::string& tok, const std::string& where, const char* what, bool allow_negative) {
  const double v = number(tok, where, what);
  if (v > kScenarioMaxMs || v < (allow_negative ? -kScenarioMaxMs : 0.0))
    throw std::runtime_error(where + ": " + what + " " + tok + " ms outside [" + (allow_negative ? "-1e8" : "0") +
                             ", 1e8] ms");
  return ms_to_ns(v);
}

Step feature_at(TimeNs at, double x, double y, double z, double vx, double vy, double vz, const char* label) {
  Step s;
  s.at = at;
  s.kind = StepKind::Feature;
  s.p[0] = x;
  s.p[1] = y;
  s.p[2] = z;
  s.s[3] = vx;
  s.s[4] = vy;
  s.s[5] = vz;
  s.label = label;
  return s;
}

Step simple(TimeNs at, StepKind k, const char* label) {
  Step s;
  s.at = at;
  s.kind = k;
  s.label = label;
  return s;
}

// A target moving along +x at 0.1 m/s from (0.40, 0, 0.45) for 1 s, jumping 0.1 m in y, then
// 0.5 s more, then reversing for 1 s. Each feature's s is the increment since the previous one.
void add_move(Scenario& sc, TimeNs t0, double rate_hz) {
  const TimeNs dt = static_cast<TimeNs>(1e9 / rate_hz);
  const double speed = 0.1;
  double x = 0.40;
  double y = 0.0;
  const double z = 0.45;
  TimeNs t = t0;
  auto emit = [&](double dx, double dy, const char* label) {
    x += dx;
    y += dy;
    sc.steps.push_back(feature_at(t, x, y, z, dx, dy, 0.0, label));
    t += dt;
  };
  const double step = speed / rate_hz;
  const int n1 = static_cast<int>(rate_hz * 1.0);
  const int n2 = static_cast<int>(rate_hz * 0.5);
  const int n3 = static_cast<int>(rate_hz * 1.0);
  for (int i = 0; i < n1; ++i) emit(step, 0.0, "move");
  emit(step, 0.10, "jump");
  for (int i = 0; i < n2; ++i) emit(step, 0.0, "move");
  emit(-step, 0.0, "reverse");
  for (int i = 0; i < n3; ++i) emit(-step, 0.0, "move");
}

void add_workspace(Scenario& sc, TimeNs t0) {
  sc.steps.push_back(feature_at(t0, 5.0, 0.0, 0.45, 0, 0, 0, "outside_workspace"));
  sc.steps.push_back(feature_at(t0 + 20 * kMs, 0.0, 0.0, -3.0, 0, 0, 0, "outside_workspace"));
  sc.steps.push_back(feature_at(t0 + 40 * kMs, 0.4, 0.0, 0.45, 0, 0, 2.0, "excessive_increment"));
  Step tgt = simple(t0 + 60 * kMs, StepKind::AbsoluteTarget, "target_outside_workspace");
  tgt.p[0] = 3.0;
  tgt.p[2] = 3.0;
  sc.steps.push_back(tgt);
}

void add_stale(Scenario& sc, TimeNs t0) {
  Step old = feature_at(t0, 0.4, 0.0, 0.45, 0, 0, 0, "stale");
  old.age = 2000 * kMs;
  sc.steps.push_back(old);
  Step fut = feature_at(t0 + 20 * kMs, 0.4, 0.0, 0.45, 0, 0, 0, "future");
  fut.age = -2000 * kMs;
  sc.steps.push_back(fut);
  Step ok = feature_at(t0 + 40 * kMs, 0.4, 0.0, 0.45, 0, 0, 0, "fresh");
  sc.steps.push_back(ok);
}

void add_malformed(Scenario& sc, TimeNs t0) {
  const StepKind bad[] = {StepKind::BadCrc,     StepKind::Truncated, StepKind::WrongVersion,
                          StepKind::BadLength,  StepKind::Garbage,   StepKind::BadCobs};
  TimeNs t = t0;
  for (int round = 0; round < 3; ++round) {
    for (StepKind k : bad) {
      sc.steps.push_back(simple(t, k, "malformed"));
      t += 10 * kMs;
    }
  }
}

}  // namespace

const char* to_string(StepKind k) {
  for (const auto& kn : kKinds)
    if (kn.kind == k) return kn.name;
  return "?";
}

bool is_malformed(StepKind k) {
  switch (k) {
    case StepKind::BadCrc:
    case StepKind::Truncated:
    case StepKind::WrongVersion:
    case StepKind::BadLength:
    case StepKind::Garbage:
    case StepKind::BadCobs: return true;
    default: return false;
  }
}

Scenario parse_scenario(const std::string& text, const std::string& name) {
  Scenario sc;
  sc.name = name;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const auto hash = line.find('#');
    if (hash != std::string::npos) line.erase(hash);
    std::istringstream ls(line);
    const std::string where = name + ":" + std::to_string(lineno);
    std::string t_tok;
    std::string word;
    if (!(ls >> t_tok)) continue;  // blank or comment
    Step st;
    st.at = ms_field(t_tok, where, "time", false);
    if (!(ls >> word)) throw std::runtime_error(where + ": expected a step kind");
    bool known = false;
    for (const auto& kn : kKinds)
      if (word == kn.name) {
        st.kind = kn.kind;
        known = true;
      }
    if (!known) throw std::runtime_error(where + ": unknown step '" + word + "'");
    st.label = word;
    std::vector<double> nums;
    std::string tok;
    while (ls >> tok) {
      if (tok.rfind("age=", 0) == 0) st.age = ms_field(tok.substr(4), where, "age=", true);
      else if (tok.rfind("span=", 0) == 0) st.span = ms_field(tok.substr(5), where, "span=", false);
      else if (tok.rfind("label=", 0) == 0) st.label = tok.substr(6);
      else nums.push_back(number(tok, where, "value"));
    }
    auto need = [&](std::size_t a, std::size_t b) {
      if (nums.size() != a && nums.size() != b)
 throw std::runtime_error(where + ": '" + word + "' takes " + std::to_string(a) +
                                 (a != b ? " or " + std::to_string(b) : std::string()) + " numbers");
    };
    switch (st.kind) {
      case StepKind::Feature:
        need(3, 9);
        for (int i = 0; i < 3; ++i) st.p[i] = nums[static_cast<std::size_t>(i)];
        if (nums.size() == 9)
          for (int i = 0; i < 6; ++i) st.s[i] = nums[static_cast<std::size_t>(3 + i)];
        break;
      case StepKind::AbsoluteTarget:
        need(3, 3);
        for (int i = 0; i < 3; ++i) st.p[i] = nums[static_cast<std::size_t>(i)];
        break;
      case StepKind::RelativeTarget:
        need(6, 6);
        for (int i = 0; i < 6; ++i) st.s[i] = nums[static_cast<std::size_t>(i)];
        break;
      case StepKind::Gripper:
        need(3, 3);
        for (int i = 0; i < 3; ++i) st.gripper[i] = nums[static_cast<std::size_t>(i)];
        break;
      default: need(0, 0); break;
    }
    sc.steps.push_back(st);
  }
  std::stable_sort(sc.steps.begin(), sc.steps.end(), [](const Step& a, const Step& b) { return a.at < b.at; });
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error("cannot open scenario file " + path);
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_scenario(ss.str(), path);
}

std::vector<std::string> builtin_scenario_names() { return {"move", "workspace", "stale", "malformed", "all"}; }

Scenario builtin_scenario(const std::string& name, double rate_hz) {
  if (!(rate_hz > 0.0 && rate_hz <= 10000.0)) throw std::runtime_error("feature rate must be in (0, 10000] Hz");
  Scenario sc;
  sc.name = name;
  if (name == "move") {
    add_move(sc, 0, rate_hz);
  } else if (name == "workspace") {
    add_workspace(sc, 0);
  } else if (name == "stale") {
    add_stale(sc, 0);
  } else if (name == "malformed") {
    add_malformed(sc, 0);
  } else if (name == "all") {
    sc.steps.push_back(simple(0, StepKind::ClockSync, "resync"));
    add_move(sc, 10 * kMs, rate_hz);
    TimeNs t = sc.duration() + 50 * kMs;
    add_workspace(sc, t);
    t = sc.duration() + 50 * kMs;
    add_stale(sc, t);
    t = sc.duration() + 50 * kMs;
    add_malformed(sc, t);
    t = sc.duration() + 50 * kMs;
    sc.steps.push_back(simple(t, StepKind::Stop, "stop"));
    sc.steps.push_back(simple(t + 300 * kMs, StepKind::Reset, "reset"));
  } else {
    throw std::runtime_error("unknown built-in scenario '" + name + "' (move, workspace, stale, malformed, all)");
  }
  return sc;
}

std::optional<double> parse_number(const std::string& tok) noexcept {
  // (std::stod would skip leading white space: a token has none)
  if (tok.empty() || std::isspace(static_cast<unsigned char>(tok[0])) != 0) return std::nullopt;
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(tok, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != tok.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

std::optional<std::uint64_t> parse_unsigned(const std::string& tok) noexcept {
  if (tok.empty() || tok[0] < '0' || tok[0] > '9') return std::nullopt;  // no sign, no white space
  std::size_t used = 0;
  std::uint64_t v = 0;
  try {
    v = std::stoull(tok, &used);
  } catch (const std::exception&) {
    return std::nullopt;
  }
  if (used != tok.size()) return std::nullopt;
  return v;
}

}  // namespace lieact::host::stream
