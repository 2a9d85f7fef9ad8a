// lieact_assoc: the association layer (docs/association.md) run from a configuration file over
// a recorded feature file; writes one CSV line per output (sent or refused, with the reason).
//   lieact_assoc --config <file> --features <file> [--out <file>]
// Exit status: 0 when every output was admitted, 1 when one was refused, 2 on bad input.
#include <lieact/host/association/association.hpp>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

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

int main(int argc, char** argv) {
  const char* config = nullptr;
  const char* features = nullptr;
  const char* out_path = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--config") == 0 && i + 1 < argc) config = argv[++i];
    else if (std::strcmp(argv[i], "--features") == 0 && i + 1 < argc) features = argv[++i];
    else if (std::strcmp(argv[i], "--out") == 0 && i + 1 < argc) out_path = argv[++i];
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
  const auto outs = lieact::association::replay(layer, *rec);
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
