// accuracy_table: measures the core's SO(3)/SE(3) operations against the extended-precision
// reference (lieact_test/reference.hpp) and prints a Markdown table, one row per operation and
// scalar, one column per rotation-angle zone; each cell is the maximum error over N cases
// (rad / m; for float the translation part is relative to max(1, |t|)).
//
//   accuracy_table [N] [--seed S] [--out FILE]
//
// N defaults to 20000 cases per cell, the seed to 0x11EAC7 (printed; decimal or 0x hex).
// Exit code 0 if every cell is within its tolerance, 1 otherwise, 2 on bad arguments.
// Host tool (iostream / printf allowed).
#include <lieact_test/reference.hpp>

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

namespace acc = lieact::test::accuracy;

constexpr std::uint64_t kDefaultSeed = 0x11EAC7u;

void usage(const char* argv0) {
  std::fprintf(stderr, "usage: %s [N] [--seed S] [--out FILE]\n", argv0);
}

bool parse_u64(const char* s, std::uint64_t& out) {
  if (s == nullptr || *s == '\0') return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s, &end, 0);
  if (errno != 0 || end == nullptr || *end != '\0') return false;
  out = static_cast<std::uint64_t>(v);
  return true;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t n = 20000;
  std::uint64_t seed = kDefaultSeed;
  const char* out_path = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seed") == 0 && i + 1 < argc) {
      if (!parse_u64(argv[++i], seed)) {
        usage(argv[0]);
        return 2;
      }
    } else if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) {
      out_path = argv[++i];
    } else if (std::strcmp(argv[i], "--help") == 0 || std::strcmp(argv[i], "-h") == 0) {
      usage(argv[0]);
      return 0;
    } else if (!parse_u64(argv[i], n) || n == 0 || n > 100000000u) {
      usage(argv[0]);
      return 2;
    }
  }

  std::string md;
  md += "# lieact Lie-group accuracy against the extended-precision reference\n\n";
  {
    char buf[128];
    std::snprintf(buf, sizeof buf, "Cases per cell: %" PRIu64 ", seed: %" PRIu64 " (0x%" PRIx64 ").\n\n",
                  n, seed, seed);
    md += buf;
  }
  md += "Cell = maximum over the cases of max(rotation error [rad], translation error [m] / s), "
        "s = 1 for double, max(1, |t|) for float; translations up to 2 m. Twists (log, bch) are "
        "compared directly away from pi and on the group, |log_ref(T_ref^-1 exp_ref(x))|, "
        "near and at pi; poses always on the group. Reference: 80-bit long double scaling and "
        "squaring of the 4x4 Taylor series, log by Newton on it.\n\n";
  md += "| operation | scalar | tolerance |";
  for (int zi = 0; zi < static_cast<int>(acc::Zone::count); ++zi) {
    md += " ";
    md += acc::heading(static_cast<acc::Zone>(zi));
    md += " |";
  }
  md += " result |\n|---|---|---|";
  for (int zi = 0; zi < static_cast<int>(acc::Zone::count); ++zi) md += "---|";
  md += "---|\n";

  bool all_pass = true;
  std::string failures;
  for (int oi = 0; oi < static_cast<int>(acc::Op::count); ++oi) {
    for (int si = 0; si < static_cast<int>(acc::Scalar::count); ++si) {
      const auto op = static_cast<acc::Op>(oi);
      const auto s = static_cast<acc::Scalar>(si);
      bool row_pass = true;
      md += std::string("| ") + acc::name(op) + " | " + acc::name(s) + " | " +
            fmt("%.0e", acc::tolerance(s)) + " |";
      for (int zi = 0; zi < static_cast<int>(acc::Zone::count); ++zi) {
        const auto z = static_cast<acc::Zone>(zi);
        const acc::Cell c = acc::measure(op, s, z, static_cast<int>(n), seed);
        md += " " + fmt("%.2e", c.max_err);
        if (c.branch_violations > 0) md += " (" + std::to_string(c.branch_violations) + " branch)";
        md += c.pass ? " |" : " **FAIL** |";
        if (!c.pass) {
          row_pass = false;
          char head[256];
          std::snprintf(head, sizeof head,
                        "- %s %s zone %s: max error %.3e (rot %.3e rad, trans %.3e m), "
                        "branch violations %d, worst case #%d, inputs (%s):\n  ",
                        acc::name(op), acc::name(s), acc::name(z), c.max_err, c.max_rot,
                        c.max_trans, c.branch_violations, c.worst_case, acc::input_layout(op));
          failures += head;
          for (int k = 0; k < c.n_inputs; ++k) failures += fmt("%a ", c.worst_input[k]);
          failures += "\n";
        }
      }
      md += row_pass ? " PASS |\n" : " FAIL |\n";
      all_pass = all_pass && row_pass;
      std::fprintf(stderr, "%s %s done\n", acc::name(op), acc::name(s));
    }
  }
  md += all_pass ? "\nAll cells within tolerance.\n" : "\nFailing cells (hex-float inputs):\n\n" + failures;

  std::fputs(md.c_str(), stdout);
  if (out_path != nullptr) {
    std::FILE* f = std::fopen(out_path, "w");
    if (f == nullptr || std::fputs(md.c_str(), f) < 0 || std::fclose(f) != 0) {
      std::fprintf(stderr, "accuracy_table: cannot write %s\n", out_path);
      return 2;
    }
  }
  return all_pass ? 0 : 1;
}
