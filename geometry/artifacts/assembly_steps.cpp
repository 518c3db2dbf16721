#include "geometry/artifacts/assembly_steps.hpp"

#include <fmt/format.h>

namespace zipfab::geometry {

std::string AssemblySteps::render() const {
  std::string out = fmt::format("# Assembly: {}\n\n", title_);
  if (!intro_.empty()) out += intro_ + "\n\n";
  for (std::size_t k = 0; k < steps_.size(); ++k) {
    const auto& step = steps_[k];
    out += fmt::format("## Step {}\n\n{}\n\n", k + 1, step.text);
    if (!step.parts.empty()) {
      std::string parts;
      for (const auto& part : step.parts) parts += (parts.empty() ? "" : ", ") + part;
      out += fmt::format("Parts: {}\n\n", parts);
    }
    if (!step.figure.empty())
      out += fmt::format("![{}]({})\n\n", step.caption.empty() ? step.figure : step.caption,
                         step.figure);
  }
  return out;
}

}  // namespace zipfab::geometry
