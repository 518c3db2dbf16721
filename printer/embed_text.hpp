// The text helpers MeshEmbedder's passes share: numbers read as slicers write them, numbers
// written as the G-code writer writes them, and a word's number replaced in place (the
// checksum of a numbered line fixed).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "printer/gcode_format.hpp"

namespace zipfab::printer::embed {

constexpr double z_tolerance = 0.0015;   // mm: slicers write Z with 3 decimals
constexpr double new_layer_dz = 0.0005;  // files without markers: a new Z of extrusion
constexpr std::int64_t e_scale = GcodeFormat::e_scale;

bool parse_int(std::string_view text, int& value);
bool parse_real(std::string_view text, double& value);
bool is_move_command(std::string_view name);
// Commands that stop a print for the operator.
bool is_pause_command(std::string_view name);
std::string xyz_text(double mm);
std::string e_steps_text(std::int64_t steps);
std::string percent_text(double flow);
// Replaces the number of `letter`'s word in a move line (logic_error if it has none).
void replace_number(std::string& line, char letter, const std::string& text);
// Keeps a '\r' line end when a whole line is replaced.
std::string same_ending(const std::string& original, std::string replacement);
// InputError "line N: not G-code text (binary data)" for control bytes.
void check_text(const std::string& line, std::size_t number);

}  // namespace zipfab::printer::embed
