// contained: runs one piece of long-lived work (an event-loop handler, a worker job, a streamer
// callback) so that an exception it throws is logged instead of ending the process.
#pragma once

#include <spdlog/spdlog.h>

#include <exception>
#include <string_view>
#include <utility>

namespace zipfab {

// Calls work(); an exception is logged as "<what>: <what()>" at error level and dropped. Returns
// false when work threw. For code that must go on whatever one step does: a print is worth more
// than the step that failed.
template <typename Work>
bool contained(std::string_view what, Work&& work) noexcept {
  try {
    std::forward<Work>(work)();
    return true;
  } catch (const std::exception& error) {
    spdlog::error("{}: {}", what, error.what());
  } catch (...) {
    spdlog::error("{}: an exception that is not a std::exception", what);
  }
  return false;
}

}  // namespace zipfab
