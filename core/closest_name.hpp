// closest_name: the known name a mistyped key most likely meant, for "did you mean ...?" hints.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace zipfab {

// The name within 3 edits (Levenshtein) of `key`, the closest first found; "" when none is.
std::string closest_name(std::string_view key, const std::vector<std::string_view>& names);

}  // namespace zipfab
