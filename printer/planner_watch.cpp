#include "printer/planner_watch.hpp"

#include <algorithm>

namespace zipfab::printer {

void PlannerWatch::on_ok(int planner_free, double now_s, bool move) {
  if (open_since_s_) {
    starved_s_ += std::clamp(now_s - *open_since_s_, 0.0, max_interval_s);
    open_since_s_.reset();
  }
  max_free_ = std::max(max_free_, planner_free);
  if (!move) return;
  ++move_oks_;
  if (max_free_ - planner_free <= 1) {
    ++starved_oks_;
    open_since_s_ = now_s;
  }
}

}  // namespace zipfab::printer
