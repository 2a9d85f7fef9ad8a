// gen_robot_models <data dir> <output dir>: writes <output dir>/<id>.hpp for every
// <data dir>/<id>.lieact.json overlay (and the model file it names). The committed headers in
// firmware/include/lieact/kinematics/models/ are its output; a host test regenerates them into
// the build tree and compares.
#include <lieact/host/tool_main.hpp>
#include <lieact/host/robot_model.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

static int tool_main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s <data dir> <output dir>\n", argv[0]);
    return 2;
  }
  namespace fs = std::filesystem;
  const fs::path data(argv[1]);
  const fs::path out(argv[2]);
  std::set<fs::path> overlays;  // sorted: deterministic order
  for (const auto& e : fs::directory_iterator(data)) {
    const std::string name = e.path().filename().string();
    if (name.size() > 12 && name.substr(name.size() - 12) == ".lieact.json") overlays.insert(e.path());
  }
  fs::create_directories(out);
  for (const fs::path& ov : overlays) {
    std::ifstream f(ov);
    nlohmann::json o;
    try {
      o = nlohmann::json::parse(f);
    } catch (const nlohmann::json::exception& e) {
      std::fprintf(stderr, "%s: malformed JSON: %s\n", ov.string().c_str(), e.what());
      return 1;
    }
    if (!o.contains("model") || !o["model"].is_string()) {
      std::fprintf(stderr, "%s: overlay.model: missing\n", ov.string().c_str());
      return 1;
    }
    const lieact::host::LoadResult r = lieact::host::load_robot((data / o["model"].get<std::string>()).string(), ov.string());
    if (!r) {
      std::fprintf(stderr, "%s\n", r.error.c_str());
      return 1;
    }
    const fs::path target = out / (r.model->id + ".hpp");
    std::ofstream w(target, std::ios::binary);
    w << lieact::host::model_header(*r.model);
    std::printf("wrote %s\n", target.string().c_str());
  }
  return 0;
}

int main(int argc, char** argv) {
  return lieact::host::guarded_main("gen_robot_models", [&] { return tool_main(argc, argv); });
}
