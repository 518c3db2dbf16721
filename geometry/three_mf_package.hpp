// ThreeMfPackage: mends a 3MF package (a zip) that lib3mf refuses but the slicers read: one whose
// relationships name a part that is not in it (PrusaSlicer's command line links a thumbnail it
// never writes).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace zipfab::geometry {

class ThreeMfPackage {
 public:
  // Copies `path` to `mended` without the relationships of _rels/.rels whose target is missing,
  // and returns those targets; returns none (and writes nothing) when every target is there or
  // the file is not a zip with _rels/.rels.
  static std::vector<std::string> drop_missing_relationships(const std::filesystem::path& path,
                                                             const std::filesystem::path& mended);
};

}  // namespace zipfab::geometry
