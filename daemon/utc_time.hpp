// UTC timestamps as the journal and the control protocol write them: "2026-12-15T05:01:02.345Z".
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace zipfab::daemon {

double unix_now_s();
// To the nearest millisecond; "1970-01-01T00:00:00.000Z" for 0.
std::string format_utc_time(double unix_s);
// Accepts "YYYY-MM-DDTHH:MM:SS[.fff]Z"; nullopt for anything else.
std::optional<double> parse_utc_time(std::string_view text);

}  // namespace zipfab::daemon
