// AssemblySteps: numbered assembly steps as Markdown, each with its text, the parts it uses and
// its figure (an image file written beside it, e.g. a cut sheet or a drawing of the step).
#pragma once

#include <string>
#include <vector>

namespace zipfab::geometry {

struct AssemblyStep {
  std::string text;                // Markdown
  std::vector<std::string> parts;  // what the step takes: "piece 3", "plate 1"
  std::string figure;              // file name beside the steps; empty: none
  std::string caption;             // the figure's alternative text
};

class AssemblySteps {
 public:
  AssemblySteps(std::string title, std::string intro)
      : title_(std::move(title)), intro_(std::move(intro)) {}
  void add(AssemblyStep step) { steps_.push_back(std::move(step)); }
  const std::vector<AssemblyStep>& steps() const { return steps_; }
  std::string render() const;

 private:
  std::string title_, intro_;
  std::vector<AssemblyStep> steps_;
};

}  // namespace zipfab::geometry
