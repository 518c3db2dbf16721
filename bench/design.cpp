// bench/design: examples/boat-arch.yaml from YAML to plates (no slicing), and to every plate's
// G-code, timed; goal: plates < 2 s, all G-code < 10 s on one core. Run by hand.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <sstream>
#include <vector>

#include "geometry/plate_slicer.hpp"
#include "geometry/structcurve/design_pipeline.hpp"
#include "printer/gcode_writer.hpp"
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
        << "usage: bench/design [DESIGN.yaml [RUNS]]  (default: examples/boat-arch.yaml, 3 runs)\n";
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
  const std::string path =
      argc > 1 ? argv[1] : std::string(ZIPFAB_SOURCE_DIR) + "/examples/boat-arch.yaml";
  const int runs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 3;
  const profiles::ProfileLoader loader;
  std::vector<double> plates_s, gcode_s;
  std::size_t bytes = 0, plates = 0, segments = 0, teeth = 0;
  std::vector<std::pair<std::string, double>> stages;
  for (int run = 0; run < runs; ++run) {
    const auto start = std::chrono::steady_clock::now();
    const geometry::structcurve::DesignPipeline pipeline(geometry::structcurve::Design::load(path),
                                                         loader);
    const double to_plates = seconds_since(start);
    profiles::Settings settings = pipeline.settings();
    settings.set("center_part", false, "bench");
    const printer::GcodeWriter writer(settings);
    bytes = 0;
    for (const auto& plate : pipeline.plates()) {
      std::ostringstream out;
      writer.write(geometry::PlateSlicer::slice(pipeline.plate_parts(plate), settings), out);
      bytes += out.str().size();
    }
    plates_s.push_back(to_plates);
    gcode_s.push_back(seconds_since(start));
    plates = pipeline.plates().size();
    segments = pipeline.segments().size();
    teeth = pipeline.chain().size();
    stages = pipeline.timings();
  }
  std::sort(plates_s.begin(), plates_s.end());
  std::sort(gcode_s.begin(), gcode_s.end());
  std::cout << fmt::format(
      "design bench: {} ({} teeth, {} segments, {} plates, {:.1f} MB of G-code), {} runs\n", path,
      teeth, segments, plates, bytes / 1e6, runs);
  std::cout << fmt::format(
      "  YAML → plates (no slicing): best {:.2f} s, median {:.2f} s   (goal < 2 s)\n",
      plates_s.front(), plates_s[plates_s.size() / 2]);
  std::cout << fmt::format(
      "  YAML → all G-code:          best {:.2f} s, median {:.2f} s   (goal < 10 s)\n",
      gcode_s.front(), gcode_s[gcode_s.size() / 2]);
  std::cout << "  stages of the last run:\n";
  for (const auto& [stage, s] : stages) std::cout << fmt::format("    {:<18} {:.3f} s\n", stage, s);
  return 0;
}
