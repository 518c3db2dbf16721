#include "geometry/artifacts/csv_table.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace zipfab::geometry {

namespace {

std::string field(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

void append_line(std::string& out, const std::vector<std::string>& cells) {
  for (std::size_t k = 0; k < cells.size(); ++k) out += (k ? "," : "") + field(cells[k]);
  out += "\r\n";
}

}  // namespace

CsvTable::CsvTable(std::vector<std::string> header) : header_(std::move(header)) {}

void CsvTable::add_row(std::vector<std::string> cells) {
  if (cells.size() != header_.size())
    throw std::invalid_argument(
        fmt::format("CsvTable: {} cells for {} columns", cells.size(), header_.size()));
  rows_.push_back(std::move(cells));
}

std::string CsvTable::render() const {
  std::string out;
  append_line(out, header_);
  for (const auto& row : rows_) append_line(out, row);
  return out;
}

std::string CsvTable::number(double value, int decimals) {
  return fmt::format("{:.{}f}", value, decimals);
}

}  // namespace zipfab::geometry
