/// Replay driver for the fuzz targets in builds without libFuzzer: runs
/// LLVMFuzzerTestOneInput once on every file named on the command line (the seed corpus),
/// so the targets keep compiling with g++ and the corpus stays crash-free on every host build.

#include <cstddef>
#include <cstdint>
#include <cstdio>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  static std::uint8_t buf[1 << 16];
  for (int i = 1; i < argc; ++i) {
    std::FILE* f = std::fopen(argv[i], "rb");
    if (f == nullptr) {
      std::fprintf(stderr, "cannot open %s\n", argv[i]);
      return 1;
    }
    const std::size_t n = std::fread(buf, 1, sizeof buf, f);
    std::fclose(f);
    LLVMFuzzerTestOneInput(buf, n);
  }
  std::printf("replayed %d inputs\n", argc - 1);
  return argc > 1 ? 0 : 1;
}
