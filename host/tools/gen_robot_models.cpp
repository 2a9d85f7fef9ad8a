// gen_robot_models <data dir> <output dir>: writes <output dir>/<id>.hpp for every
// <data dir>/<id>.lieact.json overlay (and the model file it names). The committed headers in
// firmware/include/lieact/kinematics/models/ are its output; a host test regenerates them into
// the build tree and compares.
#include <lieact/host/cli.hpp>
#include <lieact/host/robot_model.hpp>

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

static int tool_main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::string data_dir, out_dir;
  lieact::host::cli::App app("gen_robot_models", "Writes <output dir>/<id>.hpp for every <data dir>/<id>.lieact.json robot overlay.",
                             {{0, "every header was written"}, {1, "an overlay or the model it names is malformed"}});
  app.add_option("data_dir", data_dir, "folder of the <id>.lieact.json overlays and their model files")->required();
  app.add_option("output_dir", out_dir, "folder the headers are written into (created)")->required();
  if (const auto rc = app.parse_args(argc, argv)) return *rc;
  const fs::path data(data_dir);
  const fs::path out(out_dir);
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
