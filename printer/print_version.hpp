// The generator name and version written into G-code headers and print manifests.
#pragma once

#include <string_view>

namespace zipfab::printer {

#ifdef ZIPFAB_VERSION
inline constexpr std::string_view generator_version = ZIPFAB_VERSION;
#else
inline constexpr std::string_view generator_version = "0.1.0";  // keep in step with project()
#endif
inline constexpr std::string_view generator_name = "zipfab";

}  // namespace zipfab::printer
