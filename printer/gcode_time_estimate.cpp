#include "printer/gcode_time_estimate.hpp"

#include <algorithm>
#include <cmath>

namespace zipfab::printer {

namespace {

// Moves are planned in windows: when 2 * window moves are buffered, the first `window` are
// planned with the rest as look-ahead and committed.
constexpr std::size_t window = 64;
constexpr double min_feed_mm_s = 0.1;

}  // namespace

GcodeTimeEstimate::GcodeTimeEstimate(double acceleration_mm_s2)
    : acceleration_(acceleration_mm_s2 > 0 ? acceleration_mm_s2 : 1000.0) {
  blocks_.reserve(2 * window + 1);
}

double GcodeTimeEstimate::trapezoid_time_s(double length, double v0, double v1, double v_max,
                                           double a) {
  if (length <= 0) return 0;
  v_max = std::max(v_max, min_feed_mm_s);
  v0 = std::clamp(v0, 0.0, v_max);
  v1 = std::clamp(v1, 0.0, v_max);
  const double accelerate = (v_max * v_max - v0 * v0) / (2 * a);
  const double decelerate = (v_max * v_max - v1 * v1) / (2 * a);
  if (accelerate + decelerate <= length)
    return (v_max - v0) / a + (v_max - v1) / a + (length - accelerate - decelerate) / v_max;
  const double peak_squared = (2 * a * length + v0 * v0 + v1 * v1) / 2;
  if (peak_squared < std::max(v0 * v0, v1 * v1)) {
    // The speeds cannot be joined within the move (only after look-ahead was cut short):
    // take the mean speed.
    return 2 * length / std::max(v0 + v1, min_feed_mm_s);
  }
  const double peak = std::sqrt(peak_squared);
  return (peak - v0) / a + (peak - v1) / a;
}

void GcodeTimeEstimate::add_move(double dx, double dy, double dz, double de, double feed_mm_s) {
  Block block;
  const double xyz = std::sqrt(dx * dx + dy * dy + dz * dz);
  if (xyz > 1e-9) {
    block.length = xyz;
    block.dir[0] = dx / xyz;
    block.dir[1] = dy / xyz;
    block.dir[2] = dz / xyz;
  } else if (std::fabs(de) > 1e-9) {
    block.length = std::fabs(de);
    block.dir[3] = de > 0 ? 1.0 : -1.0;
  } else {
    return;
  }
  block.v_max = std::max(feed_mm_s, min_feed_mm_s);
  if (have_last_dir_) {
    // Grbl/Marlin convention: cos_theta is the cosine between the reversed previous direction
    // and the new one; -1 is a straight line, +1 a full reversal.
    double cos_theta = 0;
    for (int i = 0; i < 4; ++i) cos_theta -= last_dir_[i] * block.dir[i];
    const double limit = std::min(last_v_max_, block.v_max);
    if (cos_theta > 0.999999) {
      block.junction_max = 0;
    } else if (cos_theta < -0.999999) {
      block.junction_max = limit;
    } else {
      const double sin_half = std::sqrt(0.5 * (1.0 - cos_theta));
      const double v2 =
          acceleration_ * junction_deviation_mm * sin_half / std::max(1.0 - sin_half, 1e-12);
      block.junction_max = std::min(std::sqrt(v2), limit);
    }
  }
  std::copy(block.dir, block.dir + 4, last_dir_);
  last_v_max_ = block.v_max;
  have_last_dir_ = true;
  blocks_.push_back(block);
  if (blocks_.size() >= 2 * window) {
    plan(blocks_, start_speed_);
    commit(window);
  }
}

void GcodeTimeEstimate::plan(std::vector<Block>& blocks, double first_entry) const {
  if (blocks.empty()) return;
  const double a = acceleration_;
  // Backward: every entry speed low enough to stop at the end of the window.
  double next_entry = 0;
  for (std::size_t i = blocks.size(); i-- > 1;) {
    Block& block = blocks[i];
    block.entry =
        std::min(block.junction_max, std::sqrt(next_entry * next_entry + 2 * a * block.length));
    next_entry = block.entry;
  }
  blocks[0].entry = first_entry;
  // Forward: every entry speed reachable from the one before.
  for (std::size_t i = 0; i + 1 < blocks.size(); ++i) {
    const double reachable =
        std::sqrt(blocks[i].entry * blocks[i].entry + 2 * a * blocks[i].length);
    blocks[i + 1].entry = std::min(blocks[i + 1].entry, reachable);
  }
}

double GcodeTimeEstimate::blocks_time(const std::vector<Block>& blocks, std::size_t count) const {
  double total = 0;
  for (std::size_t i = 0; i < count && i < blocks.size(); ++i) {
    const double exit = i + 1 < blocks.size() ? blocks[i + 1].entry : 0.0;
    total +=
        trapezoid_time_s(blocks[i].length, blocks[i].entry, exit, blocks[i].v_max, acceleration_);
  }
  return total;
}

void GcodeTimeEstimate::commit(std::size_t count) {
  committed_s_ += blocks_time(blocks_, count);
  start_speed_ = count < blocks_.size() ? blocks_[count].entry : 0.0;
  blocks_.erase(blocks_.begin(), blocks_.begin() + static_cast<std::ptrdiff_t>(count));
}

double GcodeTimeEstimate::total_s() const {
  std::vector<Block> rest = blocks_;
  plan(rest, start_speed_);
  return committed_s_ + dwell_s_ + blocks_time(rest, rest.size());
}

}  // namespace zipfab::printer
