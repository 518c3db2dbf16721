#include "printer/slicer_pause.hpp"

#include <string_view>

#include "printer/gcode_reader.hpp"

namespace zipfab::printer {

namespace {

bool is_mesh_comment(std::string_view line) {
  while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
  if (!line.starts_with(';')) return false;
  line.remove_prefix(1);
  while (!line.empty() && line.front() == ' ') line.remove_prefix(1);
  return line.starts_with("ZIPFAB_MESH");
}

}  // namespace

std::optional<SlicerPauseMark> SlicerPause::find(std::istream& in) {
  GcodeReader reader;
  std::optional<double> last_extrusion_z;
  std::string line;
  while (std::getline(in, line)) {
    const GcodeMove* move = reader.read_line(line);
    if (move != nullptr && move->kind == MoveKind::extrusion) last_extrusion_z = move->to.z;
    if (!last_extrusion_z) continue;
    if (reader.command().name == "M601")
      return SlicerPauseMark{reader.line_number(), "M601", *last_extrusion_z};
    if (is_mesh_comment(line))
      return SlicerPauseMark{reader.line_number(), ";ZIPFAB_MESH", *last_extrusion_z};
  }
  return std::nullopt;
}

void SlicerPause::strip(std::istream& in, std::ostream& out, const SlicerPauseMark& mark) {
  std::string line;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (number == mark.line) {
      const bool crlf = !line.empty() && line.back() == '\r';
      if (crlf) line.pop_back();
      if (!line.starts_with(';')) line = "; " + line;
      line += " ; zipfab's mesh pause replaces it";
      if (crlf) line += '\r';
    }
    out << line << '\n';
  }
}

}  // namespace zipfab::printer
