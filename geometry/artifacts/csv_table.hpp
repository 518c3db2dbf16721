// CsvTable: a table written as CSV (RFC 4180: comma-separated, CRLF line ends, a field with a
// comma, quote or line break quoted and its quotes doubled), e.g. a cut list; the header names
// each column's unit.
#pragma once

#include <string>
#include <vector>

namespace zipfab::geometry {

class CsvTable {
 public:
  explicit CsvTable(std::vector<std::string> header);

  // std::invalid_argument when the cell count differs from the header's.
  void add_row(std::vector<std::string> cells);
  std::string render() const;
  std::size_t rows() const { return rows_.size(); }

  // A number with a fixed count of decimals ("12.50"), as spreadsheets read it.
  static std::string number(double value, int decimals);

 private:
  std::vector<std::string> header_;
  std::vector<std::vector<std::string>> rows_;
};

}  // namespace zipfab::geometry
