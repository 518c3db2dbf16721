// Fuzz target: an upload's body as the web server reads it (POST /api/files/local): the
// Content-Type's boundary and the multipart parts. MultipartForm must take it apart or refuse it
// with an InputError, never crash, and every part must lie inside the body.
//
// Input: the Content-Type header's value, a line feed, then the body.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "core/input_error.hpp"
#include "daemon/multipart_form.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  const auto newline = input.find('\n');
  if (newline == std::string_view::npos) return 0;
  const std::string_view body = input.substr(newline + 1);
  try {
    const auto boundary = zipfab::daemon::MultipartForm::boundary_of(input.substr(0, newline));
    const auto form = zipfab::daemon::MultipartForm::parse(body, boundary);
    for (const auto& part : form.parts())
      if (part.offset > body.size() || part.size > body.size() - part.offset) std::abort();
  } catch (const zipfab::InputError&) {
  }
  return 0;
}
