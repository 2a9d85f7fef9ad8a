// lieact_assoc: the association layer (docs/association.md) run from a configuration file over
// a recorded feature file; writes one CSV line per output (sent or refused, with the reason).
//   lieact_assoc --config <file> --features <file> [--out <file>]
//                [--dds <domain> [--secure <dir> <identity>] [--linger <s>]]
// --dds: live on DDS (lieact_assoc_dds.cpp) instead of the offline replay.
// Exit status: 0 when every output was admitted, 1 when one was refused, 2 on bad input.
#include <lieact/host/tool_main.hpp>
#include <lieact/host/association/association.hpp>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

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
  const char* config = nullptr;
  const char* features = nullptr;
  const char* out_path = nullptr;
  long dds_domain = -1;
  double linger = 2.0;
  const char* sec_dir = nullptr;
  const char* sec_who = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) config = argv[++i];
    else if (std::strcmp(argv[i], "--features") == 0 && i + 1 < argc) features = argv[++i];
    else if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) out_path = argv[++i];
    else if (std::strcmp(argv[i], "--dds") == 0 && i + 1 < argc) dds_domain = std::strtol(argv[++i], nullptr, 10);
    else if (std::strcmp(argv[i], "--linger") == 0 && i + 1 < argc) linger = std::strtod(argv[++i], nullptr);
    else if (std::strcmp(argv[i], "--secure") == 0 && i + 2 < argc) {
      sec_dir = argv[++i];
      sec_who = argv[++i];
    }
    else {
      std::fprintf(stderr, "usage: lieact_assoc --config <file> --features <file> [--out <file>]\n");
      return 2;
    }
  }
  if (config == nullptr || features == nullptr) {
    std::fprintf(stderr, "usage: lieact_assoc --config <file> --features <file> [--out <file>]\n");
    return 2;
  }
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
    if (sec_dir != nullptr) {
      sec = lieact::transport::security_from_dir(sec_dir, sec_who);
    }
    try {
      const int rc = lieact::association::run_dds(layer, *rec, static_cast<dds_domainid_t>(dds_domain), sec, linger, outs);
      if (rc != 0) return rc;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "lieact_assoc: %s\n", e.what());
      return 3;
    }
#else
    std::fprintf(stderr, "lieact_assoc: built without Cyclone DDS\n");
    return 2;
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
