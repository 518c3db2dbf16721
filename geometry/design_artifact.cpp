#include "geometry/design_artifact.hpp"

#include <fmt/format.h>

#include <array>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace zipfab::geometry {

namespace {

constexpr std::array<std::pair<ArtifactRole, std::string_view>, 9> kRoleNames{{
    {ArtifactRole::cut_sheet, "cut-sheet"},
    {ArtifactRole::cut_list, "cut-list"},
    {ArtifactRole::bender_program, "bender-program"},
    {ArtifactRole::assembly_steps, "assembly-steps"},
    {ArtifactRole::figure, "figure"},
    {ArtifactRole::labels, "labels"},
    {ArtifactRole::layout, "layout"},
    {ArtifactRole::model, "model"},
    {ArtifactRole::report, "report"},
}};

}  // namespace

std::string_view to_string(ArtifactRole role) {
  for (const auto& [item, name] : kRoleNames)
    if (item == role) return name;
  return "?";
}

std::optional<ArtifactRole> artifact_role_from(std::string_view text) {
  for (const auto& [item, name] : kRoleNames)
    if (name == text) return item;
  return std::nullopt;
}

DesignArtifact DesignArtifact::text(std::string file, ArtifactRole role, std::string description,
                                    std::function<std::string()> content) {
  DesignArtifact artifact{std::move(file), role, std::move(description), {}};
  artifact.write = [content = std::move(content)](const std::filesystem::path& path) {
    std::ofstream out(path, std::ios::binary);
    out << content();
    out.close();
    if (!out) throw std::runtime_error(fmt::format("{}: cannot write", path.string()));
  };
  return artifact;
}

}  // namespace zipfab::geometry
