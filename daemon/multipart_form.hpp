// MultipartForm: a multipart/form-data body (RFC 7578), as the slicers' OctoPrint upload and the
// web page send it, taken apart without copying: each part's name, file name, type and where its
// bytes are in the body. Hostile input gets an InputError naming the byte offset at fault.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace zipfab::daemon {

struct MultipartPart {
  std::string name;                     // Content-Disposition: form-data; name="..."
  std::optional<std::string> filename;  // filename="..." (filename*= is read too)
  std::string content_type;             // "" when the part gives none
  std::size_t offset = 0;               // of its content in the body
  std::size_t size = 0;
};

class MultipartForm {
 public:
  // The boundary of a Content-Type header "multipart/form-data; boundary=...". InputError when
  // the type is another one or has no usable boundary (1 to 70 characters, RFC 2046).
  static std::string boundary_of(std::string_view content_type);

  // The parts of `body`. InputError "byte N: why" when the body does not start with the
  // boundary, a part has no Content-Disposition form-data header, a header is malformed, or the
  // closing boundary is missing (a cut-off upload).
  static MultipartForm parse(std::string_view body, std::string_view boundary);

  const std::vector<MultipartPart>& parts() const { return parts_; }
  // The first part called `name`, or nullptr.
  const MultipartPart* find(std::string_view name) const;

 private:
  std::vector<MultipartPart> parts_;
};

}  // namespace zipfab::daemon
