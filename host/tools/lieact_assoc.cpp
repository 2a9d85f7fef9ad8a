// lieact_assoc: the association layer (docs/association.md) run from a configuration file over
// a recorded feature file; writes one CSV line per output (sent or refused, with the reason).
//   lieact_assoc --config <file> --features <file> [--out <file>]
//                [--dds <domain> [--secure <dir> <identity>] [--linger <s>]]
// --dds: live on DDS (lieact_assoc_dds.cpp) instead of the offline replay.
// Exit status: 0 when every output was admitted, 1 when one was refused, 2 on bad usage or
// input, 3 a DDS error, 4 no joint states on DDS (lieact_assoc --help).
#include <lieact/host/cli.hpp>
#include <lieact/host/association/association.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#ifdef LIEACT_ASSOC_DDS
#include <lieact/host/transport/dds.hpp>
namespace lieact::association {
int run_dds(Layer& layer, const std::vector<Record>& records, dds_domainid_t domain,
            const std::optional<transport::Security>& sec, double linger_s, std::vector<Output>& outs);
}
#endif

namespace {

bool slurp(const char* path, std::string& out) {
  std::ifstream f(path);
  if (!f) return false;
  std::ostringstream s;
  s << f.rdbuf();
  out = s.str();
  return true;
}

}  // namespace

static int tool_main(int argc, char** argv) {
  namespace cli = lieact::host::cli;
  std::string config_s, features_s, out_s;
  long long dds_domain = -1;
  double linger = 2.0;
  std::vector<std::string> secure;
  cli::App app("lieact_assoc",
               "The association layer (docs/association.md) from a configuration file over a recorded feature\n"
               "file; one CSV line per output (sent or refused, with the reason).",
               {{0, "every output was admitted"},
                {1, "an output was refused"},
                {2, "usage error (unknown option, missing value, bad number), or a configuration or feature file that "
                    "cannot be read or parsed"},
                {3, "a DDS error (--dds)"},
                {4, "no joint states on DDS (--dds)"}});
  app.add_option("--config", config_s, "the association configuration file")->required();
  app.add_option("--features", features_s, "the recorded feature file")->required();
  app.add_option("--out", out_s, "the output CSV file (default: standard output)");
  CLI::Option* dds = app.add_option("--dds", dds_domain, "run live on this DDS domain instead of the offline replay")->transform(cli::dds_domain());
  app.add_option("--secure", secure, "DDS Security: the folder of the governance, permissions and certificates, and the identity")
      ->expected(2)
      ->type_name("<dir> <identity>")
      ->needs(dds);
  app.add_option("--linger", linger, "seconds the tool pose is watched after the recording (--dds)")
      ->capture_default_str()
      ->check(cli::real(0, 3600));
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
#ifndef LIEACT_ASSOC_DDS
  if (dds_domain >= 0) return app.usage_error("--dds: this build has no Cyclone DDS");
#endif
  const char* config = config_s.c_str();
  const char* features = features_s.c_str();
  const char* out_path = out_s.empty() ? nullptr : out_s.c_str();
  std::string ctext, ftext, err;
  if (!slurp(config, ctext) || !slurp(features, ftext)) {
    std::fprintf(stderr, "lieact_assoc: cannot read %s\n", !slurp(config, ctext) ? config : features);
    return 2;
  }
  const auto cfg = lieact::association::parse_config(ctext, err);
  if (!cfg) {
    std::fprintf(stderr, "lieact_assoc: %s: %s\n", config, err.c_str());
    return 2;
  }
  const auto rec = lieact::association::parse_records(ftext, err);
  if (!rec) {
    std::fprintf(stderr, "lieact_assoc: %s: %s\n", features, err.c_str());
    return 2;
  }
  lieact::association::Layer layer(*cfg);
  std::vector<lieact::association::Output> outs;
  if (dds_domain >= 0) {
#ifdef LIEACT_ASSOC_DDS
    std::optional<lieact::transport::Security> sec;
    if (!secure.empty()) sec = lieact::transport::security_from_dir(secure[0], secure[1]);
    try {
      const int rc = lieact::association::run_dds(layer, *rec, static_cast<dds_domainid_t>(dds_domain), sec, linger, outs);
      if (rc != 0) return rc;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "lieact_assoc: %s\n", e.what());
      return 3;
    }
#endif
  } else {
    outs = lieact::association::replay(layer, *rec);
  }
  std::ofstream file;
  if (out_path != nullptr) file.open(out_path);
  std::ostream& o = out_path != nullptr ? static_cast<std::ostream&>(file) : std::cout;
  o << lieact::association::output_csv_header() << '\n';
  for (const auto& x : outs) o << lieact::association::to_csv(x) << '\n';
  const auto& s = layer.stats();
  std::fprintf(stderr,
               "lieact_assoc: %llu sensor, %llu intention, %llu anti, %llu joint samples; %llu outputs, %llu refused, "
               "%llu clamped, %llu deadband, %llu first-order fallbacks, worst first-order error %.3e\n",
               static_cast<unsigned long long>(s.sensor), static_cast<unsigned long long>(s.intention),
               static_cast<unsigned long long>(s.anti), static_cast<unsigned long long>(s.joints),
               static_cast<unsigned long long>(s.outputs), static_cast<unsigned long long>(s.refused),
               static_cast<unsigned long long>(s.clamped), static_cast<unsigned long long>(s.deadband),
               static_cast<unsigned long long>(s.fell_back), s.worst_first_order_error);
  return s.refused == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("lieact_assoc", [&] { return tool_main(argc, argv); });
}
