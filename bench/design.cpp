// bench/design: a design (default examples/boat-arch.yaml) from YAML to its plates (the kind's
// build, no slicing), and through the plate loop to every output file (STL, G-code, manifests,
// artifacts) in a temporary directory, timed; goal: plates < 2 s, all G-code < 10 s. Run by hand.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <iostream>
#include <thread>
#include <vector>

#include "geometry/design_file.hpp"
#include "output/plate_loop.hpp"
#include "profiles/profile_loader.hpp"

using namespace zipfab;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int run_bench(int argc, char** argv);

int main(int argc, char** argv) {
  if (argc > 1 && (std::string(argv[1]) == "-h" || std::string(argv[1]) == "--help")) {
    std::cout
        << "usage: bench/design [DESIGN.yaml [RUNS [THREADS]]]  (default: examples/boat-arch.yaml, "
           "3 runs, one thread per core)\n";
    return 0;
  }
  try {
    return run_bench(argc, argv);
  } catch (const std::exception& error) {
    std::cerr << "bench/design: " << error.what() << "\n";
    return 2;
  }
}

int run_bench(int argc, char** argv) {
  namespace fs = std::filesystem;
  const std::string path =
      argc > 1 ? argv[1] : std::string(ZIPFAB_SOURCE_DIR) + "/examples/boat-arch.yaml";
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  output::PlateLoopOptions options;
  options.threads = argc > 3 ? static_cast<unsigned>(std::max(0, std::atoi(argv[3]))) : 0;
  const profiles::ProfileLoader loader;
  const fs::path dir =
      fs::temp_directory_path() / fmt::format("zipfab-bench-design-{}", ::getpid()) / "out";
  std::vector<double> plates_s, outputs_s;
  std::uintmax_t bytes = 0;
  std::size_t plates = 0, artifacts = 0;
  std::vector<std::pair<std::string, double>> stages;
  for (int run = 0; run < runs; ++run) {
    fs::remove_all(dir);
    const auto start = std::chrono::steady_clock::now();
    const geometry::DesignFile design = geometry::DesignFile::load(path);
    const geometry::DesignBuild build = design.build(loader);
    plates_s.push_back(seconds_since(start));
    AtomicOutput out(dir);
    const auto written = output::PlateLoop::write(design, build, out, options);
    out.commit();
    outputs_s.push_back(seconds_since(start));
    bytes = 0;
    for (const auto& plate : written.plates) bytes += fs::file_size(dir / plate.gcode);
    plates = written.plates.size();
    artifacts = written.artifacts.size();
    stages = written.timings;
  }
  fs::remove_all(dir.parent_path());
  std::sort(plates_s.begin(), plates_s.end());
  std::sort(outputs_s.begin(), outputs_s.end());
  std::cout << fmt::format(
      "design bench: {} ({} plates, {:.1f} MB of G-code, {} artifacts), {} runs, {} thread(s)\n",
      path, plates, bytes / 1e6, artifacts, runs,
      options.threads ? options.threads : std::thread::hardware_concurrency());
  std::cout << fmt::format(
      "  YAML → plates (no slicing):      best {:.2f} s, median {:.2f} s   (goal < 2 s)\n",
      plates_s.front(), plates_s[plates_s.size() / 2]);
  std::cout << fmt::format(
      "  YAML → every file (G-code too):  best {:.2f} s, median {:.2f} s   (goal < 10 s)\n",
      outputs_s.front(), outputs_s[outputs_s.size() / 2]);
  std::cout << "  stages of the last run:\n";
  for (const auto& [stage, s] : stages) std::cout << fmt::format("    {:<18} {:.3f} s\n", stage, s);
  return 0;
}
