// The wire_scaffold tests' frames (the spec's 3.175 mm steel rod, a square portal pushed
// sideways, the 2×2×2 cube with its face diagonals) and their small helpers.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "core/input_error.hpp"
#include "geometry/wire_scaffold/frame_model.hpp"

namespace zipfab::geometry::wire_scaffold::test {

// Steel, 3.175 mm (1/8 in) rods, as in the spec's cube.
inline RodSection steel_3175() {
  return {3.175, 200000, 79300};
}

// A square frame of side `side_mm` in the XZ plane, feet 0, 1 fixed, top 2 (above 1), 3 (above
// 0); pushed sideways at 3.
inline FrameModel square_portal(double side_mm, double push_N) {
  FrameModel model;
  model.nodes_mm = {{0, 0, 0}, {side_mm, 0, 0}, {side_mm, 0, side_mm}, {0, 0, side_mm}};
  model.rods = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  model.section = steel_3175();
  model.supports = {{0, Support::fixed}, {1, Support::fixed}};
  model.loads = {{3, {push_N, 0, 0}}};
  return model;
}

// The 2×2×2 lattice of side `side_mm` (node = x + 2y + 4z) with the 6 face diagonals of
// frame_solver_test (what auto-scaffolding a cube gives: its triangulated faces); the bottom 4
// pinned and `top_load` on each of the top 4.
inline FrameModel cube(double side_mm, const Vec3& top_load_N) {
  FrameModel model;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 2; ++y)
      for (int x = 0; x < 2; ++x) model.nodes_mm.push_back({side_mm * x, side_mm * y, side_mm * z});
  model.rods = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3}, {4, 6}, {5, 7}, {0, 4},
                {1, 5}, {2, 6}, {3, 7}, {0, 3}, {4, 7}, {0, 5}, {2, 7}, {0, 6}, {1, 7}};
  model.section = steel_3175();
  for (int node = 0; node < 4; ++node) model.supports.push_back({node, Support::pinned});
  for (int node = 4; node < 8; ++node) model.loads.push_back({node, top_load_N});
  return model;
}

// The message of the InputError `action` throws; a test failure when it throws none.
inline std::string error_message(const std::function<void()>& action) {
  try {
    action();
  } catch (const InputError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no InputError";
  return "";
}

// A cut list's rows and cells (no cell of ours is quoted: numbers and node indices only).
inline std::vector<std::vector<std::string>> csv_rows(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::vector<std::string> cells;
    std::istringstream fields(line);
    for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

// How often `what` occurs in `text`.
inline std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t found = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++found;
  return found;
}

}  // namespace zipfab::geometry::wire_scaffold::test
