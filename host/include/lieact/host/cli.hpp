#pragma once
/// Command-line parsing of the host tools (host/tools/) on CLI11 (Debian libcli11-dev, 2.1.2):
/// an App per tool whose --help ends with the tool's exit statuses, one parse step that turns
/// every usage error into exit status 2 and one line on stderr naming the option and the text,
/// and the validators several tools share.
///
/// Exit statuses every tool keeps: 0 pass, 1 a check failed (each tool says which), 2 usage
/// error, 3 an error reported in one line (tool_main.hpp, kExitError). A tool documents any
/// further status it has (lieact_assoc: 4) in its App, so that --help shows it.
///
/// Whole numbers: `whole`, `count`, `can_node`, `dds_domain` read decimal only (key ids and the
/// like that take 0x... say so with `any_base`) and hand CLI11 the number rewritten in plain
/// decimal, so that a leading zero is not read as octal by CLI11's own conversion (strtoll base
/// 0). Attach them with `->transform(...)`, not `->check(...)`: CLI11 2.1.2's check() marks
/// every validator non-modifying, so the rewrite would be lost.
#include <lieact/host/tool_main.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace lieact::host::cli {

inline constexpr int kExitPass = 0;   ///< the run passed / did what it was asked
inline constexpr int kExitFail = 1;   ///< a check failed (the tool's --help says which)
inline constexpr int kExitUsage = 2;  ///< unknown option, missing value, bad number, ...

/// One documented exit status of a tool.
struct ExitStatus {
  int code;
  std::string meaning;
};

/// A tool's command line. `statuses` gives what 0 and 1 (and any tool-specific status) mean for
/// this tool; 2 and 3 get the project's meaning unless the tool gives its own.
class App : public CLI::App {
 public:
  App(std::string tool, std::string summary, std::vector<ExitStatus> statuses) : CLI::App(std::move(summary), tool), tool_(tool) {
    auto has = [&](int c) {
      for (const ExitStatus& s : statuses)
        if (s.code == c) return true;
      return false;
    };
    if (!has(kExitUsage)) statuses.push_back({kExitUsage, "usage error (unknown option, missing value, bad number)"});
    if (!has(kExitError))
      statuses.push_back({kExitError, "an error the tool reported in one line (a lost link, an unreadable file, ...)"});
    std::sort(statuses.begin(), statuses.end(), [](const ExitStatus& a, const ExitStatus& b) { return a.code < b.code; });
    std::string f = "Exit status:";
    for (const ExitStatus& s : statuses) f += "\n  " + std::to_string(s.code) + "  " + s.meaning;
    footer(f);
    get_formatter()->column_width(40);
    // A repeated option keeps its last value, as the hand-written parsers did (CLI11 refuses it
    // by default). Repeatable options (lists) say ->multi_option_policy(TakeAll) themselves.
    option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  }

  /// Parses the command line. Empty: go on. Otherwise the status to end the tool with: 0 after
  /// --help (printed on stdout), 2 after a usage error (one line on stderr).
  [[nodiscard]] std::optional<int> parse_args(int argc, char** argv) {
    try {
      parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
      std::fputs(help().c_str(), stdout);
      return kExitPass;
    } catch (const CLI::CallForAllHelp&) {
      std::fputs(help("", CLI::AppFormatMode::All).c_str(), stdout);
      return kExitPass;
    } catch (const CLI::ParseError& e) {
      // CLI11 checks required arguments before it reports the left-over ones: an unknown option
      // is named first, whatever else is wrong.
      for (const std::string& r : remaining())
        if (r.size() > 1 && r[0] == '-') return usage_error("unknown option '" + r + "'");
      if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr && !remaining().empty())
        return usage_error("unexpected argument '" + remaining().front() + "'");
      if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) != nullptr) return usage_error(missing_value(e.what()));
      return usage_error(e.what());
    }
    // Under TakeLast (above) CLI11 2.1.2 does not check the least count of an option of several
    // values (`--secure <dir> <identity>` given one word): each use must bring all of them.
    for (const CLI::Option* o : get_options()) {
      const int n = o->get_expected_min();
      if (n > 1 && o->count() % static_cast<std::size_t>(n) != 0)
        return usage_error(o->get_name() + " needs " + std::to_string(n) + " values");
    }
    return std::nullopt;
  }

  /// Prints `<tool>: <what> (see <tool> --help)` on stderr; returns 2. For the checks CLI11
  /// cannot express (exactly one of two options, ...).
  int usage_error(const std::string& what) const {
    std::fflush(stdout);
    std::fprintf(stderr, "%s: %s (see %s --help)\n", tool_.c_str(), what.c_str(), tool_.c_str());
    return kExitUsage;
  }

 private:
  /// CLI11 2.1.2 says "--node: 1 required INT:1..127 missing"; this says "--node needs a value".
  static std::string missing_value(const std::string& what) {
    const std::size_t colon = what.find(": ");
    if (colon == std::string::npos) return what;
    const std::string name = what.substr(0, colon), rest = what.substr(colon + 2);
    if (rest.size() > 8 && rest.compare(rest.size() - 8, 8, " missing") == 0) {
      const std::size_t sp = rest.find(' ');
      const std::string n = rest.substr(0, sp);
      return name + (n == "1" ? " needs a value" : " needs " + n + " values");
    }
    return name + ": " + rest;
  }

  std::string tool_;
};

/// Reads `text` as a whole number in `base` (0: 0x.../0... prefixes too), nothing else in it.
inline bool read_whole(const std::string& text, int base, long long& out) {
  if (text.empty() || std::isspace(static_cast<unsigned char>(text[0])) != 0) return false;
  char* end = nullptr;
  errno = 0;
  out = std::strtoll(text.c_str(), &end, base);
  return errno == 0 && end != nullptr && *end == '\0';
}

namespace detail {

inline std::string range_text(long long lo, long long hi) {
  if (hi == LLONG_MAX) return ">= " + std::to_string(lo);
  return std::to_string(lo) + ".." + std::to_string(hi);
}

inline CLI::Validator whole_in(long long lo, long long hi, int base, std::string name) {
  const std::string range = range_text(lo, hi);
  return CLI::Validator(
      [lo, hi, base, range](std::string& text) -> std::string {
        long long v = 0;
        if (!read_whole(text, base, v)) return "'" + text + "' is not a whole number";
        if (v < lo || v > hi)
          return "'" + text + "' is " + (hi == LLONG_MAX ? "less than " + std::to_string(lo) : "not in " + range);
        text = std::to_string(v);  // plain decimal for CLI11's own conversion
        return {};
      },
      range, std::move(name));
}

}  // namespace detail

/// A whole decimal number in [lo, hi].
inline CLI::Validator whole(long long lo, long long hi = LLONG_MAX) { return detail::whole_in(lo, hi, 10, "whole"); }

/// A whole number in [lo, hi], decimal, 0x... hexadecimal or 0... octal.
inline CLI::Validator any_base(long long lo, long long hi) { return detail::whole_in(lo, hi, 0, "any_base"); }

/// A count of at least one (frames, repetitions).
inline CLI::Validator count() { return whole(1); }

/// A CANopen node id (CiA 301): 1..127.
inline CLI::Validator can_node() { return detail::whole_in(1, 127, 10, "can_node"); }

/// A DDS domain id (0..232, the range the DDS port mapping covers).
inline CLI::Validator dds_domain() { return detail::whole_in(0, 232, 10, "dds_domain"); }

/// A finite decimal number in [lo, hi].
inline CLI::Validator real(double lo, double hi) {
  char desc[64];
  std::snprintf(desc, sizeof desc, "%g..%g", lo, hi);
  return CLI::Validator(
      [lo, hi, range = std::string(desc)](std::string& text) -> std::string {
        char* end = nullptr;
        errno = 0;
        const bool blank = text.empty() || std::isspace(static_cast<unsigned char>(text[0])) != 0;
        const double v = blank ? 0.0 : std::strtod(text.c_str(), &end);
        if (blank || errno != 0 || end == nullptr || *end != '\0' || !std::isfinite(v))
          return "'" + text + "' is not a number";
        if (v < lo || v > hi) return "'" + text + "' is not in " + range;
        return {};
      },
      desc, "real");
}

/// A network interface name as the kernel takes it: 1..15 characters (IFNAMSIZ), no '/' or
/// white space.
inline CLI::Validator interface_name() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.empty() || text.size() > 15 || text.find_first_of("/ \t\n") != std::string::npos)
          return "'" + text + "' is not an interface name (1..15 characters, no '/' or spaces)";
        return {};
      },
      "", "interface_name");
}

/// One of the given words.
inline CLI::Validator one_of(std::initializer_list<const char*> words) {
  std::vector<std::string> w(words.begin(), words.end());
  std::string list;
  for (const std::string& s : w) list += (list.empty() ? "" : "|") + s;
  return CLI::Validator(
      [w, list](std::string& text) -> std::string {
        for (const std::string& s : w)
          if (text == s) return {};
        return "'" + text + "' is not one of " + list;
      },
      list, "one_of");
}

/// The wire version of a link to a controller (docs/wire.md): `--key <file>` for wire v2 or
/// `--insecure-v1` for the old v1 stream, named so; exactly one of them. Add it with `add_to`
/// before parsing, `check` it after.
struct WireVersion {
  std::string key_file;      ///< --key (empty: v1)
  bool insecure_v1 = false;  ///< --insecure-v1
  CLI::Option* key = nullptr;

  void add_to(App& app, const std::string& v1_what) {
    key = app.add_option("--key", key_file, "the wire v2 key file (lieact_keygen)");
    app.add_flag("--insecure-v1", insecure_v1, v1_what + ", by name")->excludes(key);
  }

  /// Empty, or the usage error's status: neither option given, or --key in a build without
  /// wire v2 (`v2_built` false: mbedTLS not found). Both given CLI11 refuses at parse time.
  [[nodiscard]] std::optional<int> check(const App& app, bool v2_built) const {
    if (key_file.empty() && !insecure_v1) return app.usage_error("one of --key <file> (wire v2) and --insecure-v1 (v1) is required");
    if (!key_file.empty() && !v2_built) return app.usage_error("--key: this build has no wire v2 (mbedTLS not found)");
    return std::nullopt;
  }
};

}  // namespace lieact::host::cli
