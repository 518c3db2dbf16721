// RodMaterial: what a wire scaffold's rods are made of (profiles/rods/NAME.yaml): Young's and
// shear modulus and the yield stress the frame analysis checks against.
#pragma once

#include <filesystem>
#include <string>

namespace zipfab::profiles {

class ProfileLoader;

struct RodMaterial {
  std::string name;
  double E_MPa = 0;
  double G_MPa = 0;
  double yield_MPa = 0;
  std::filesystem::path file;  // where it was read from

  // Poisson's ratio the two moduli imply, E / (2G) - 1: a check on the units.
  double poisson_ratio() const { return E_MPa / (2 * G_MPa) - 1; }

  // Reads one rod profile: `name`, `E_GPa`, `G_GPa`, `yield_MPa`, all required; any other key,
  // a value that is not a positive number, or moduli whose Poisson's ratio is outside (0, 0.5)
  // is an InputError naming the file, line and key.
  static RodMaterial read(const std::filesystem::path& file);
  // NAME (profiles/rods/NAME.yaml, as `--printer` finds printers) or a file.
  static RodMaterial find(const ProfileLoader& loader, const std::string& name_or_file);
};

}  // namespace zipfab::profiles
