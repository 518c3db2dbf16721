#include "daemon/multipart_form.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "core/excerpt.hpp"
#include "core/input_error.hpp"

namespace zipfab::daemon {

namespace {

constexpr std::size_t kMaxParts = 64;
constexpr std::size_t kMaxHeaderBytes = 8192;  // of one part's headers

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && (text.front() == ' ' || text.front() == '\t')) text.remove_prefix(1);
  while (!text.empty() && (text.back() == ' ' || text.back() == '\t' || text.back() == '\r'))
    text.remove_suffix(1);
  return text;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// RFC 5987: UTF-8''percent%20encoded (the charset is taken as UTF-8 whatever it says).
std::optional<std::string> extended_value(std::string_view text) {
  const auto quote = text.find("''");
  if (quote == std::string_view::npos) return std::nullopt;
  std::string out;
  for (std::size_t i = quote + 2; i < text.size(); ++i) {
    if (text[i] != '%') {
      out += text[i];
      continue;
    }
    if (i + 2 >= text.size() || hex_value(text[i + 1]) < 0 || hex_value(text[i + 2]) < 0)
      return std::nullopt;
    out += static_cast<char>(hex_value(text[i + 1]) * 16 + hex_value(text[i + 2]));
    i += 2;
  }
  return out;
}

// The parameters of a header value after its first ';': name (lower case) -> value, quoted
// strings unescaped.
std::vector<std::pair<std::string, std::string>> parameters(std::string_view value,
                                                            std::size_t at) {
  std::vector<std::pair<std::string, std::string>> out;
  std::size_t i = value.find(';');
  while (i != std::string_view::npos && i < value.size()) {
    ++i;
    const auto equals = value.find('=', i);
    if (equals == std::string_view::npos) break;
    std::string name = lower(trim(value.substr(i, equals - i)));
    std::size_t j = equals + 1;
    while (j < value.size() && value[j] == ' ') ++j;
    std::string text;
    if (j < value.size() && value[j] == '"') {
      for (++j; j < value.size() && value[j] != '"'; ++j) {
        if (value[j] == '\\' && j + 1 < value.size()) ++j;
        text += value[j];
      }
      if (j >= value.size())
        throw InputError(fmt::format("byte {}: a quoted parameter is not closed", at));
      ++j;
    } else {
      const auto end = value.find(';', j);
      text = std::string(trim(value.substr(j, end == std::string_view::npos ? end : end - j)));
      j = end == std::string_view::npos ? value.size() : end;
    }
    out.emplace_back(std::move(name), std::move(text));
    i = value.find(';', j);
  }
  return out;
}

void read_header(std::string_view line, std::size_t at, MultipartPart& part, bool& disposition) {
  const auto colon = line.find(':');
  if (colon == std::string_view::npos)
    throw InputError(fmt::format("byte {}: '{}' is not a header", at, excerpt(std::string(line))));
  const std::string name = lower(trim(line.substr(0, colon)));
  const std::string_view value = trim(line.substr(colon + 1));
  if (name == "content-type") {
    part.content_type = std::string(value);
  } else if (name == "content-disposition") {
    if (lower(trim(value.substr(0, value.find(';')))) != "form-data")
      throw InputError(fmt::format("byte {}: Content-Disposition is not form-data", at));
    disposition = true;
    for (auto& [key, text] : parameters(value, at)) {
      if (key == "name") part.name = text;
      if (key == "filename" && !part.filename) part.filename = text;
      if (key == "filename*")
        if (auto decoded = extended_value(text)) part.filename = *decoded;
    }
  }
}

}  // namespace

std::string MultipartForm::boundary_of(std::string_view content_type) {
  const auto semicolon = content_type.find(';');
  if (lower(trim(content_type.substr(0, semicolon))) != "multipart/form-data")
    throw InputError(fmt::format("Content-Type: '{}' is not multipart/form-data",
                                 excerpt(std::string(content_type))));
  for (auto& [key, value] : parameters(content_type, 0)) {
    if (key != "boundary") continue;
    if (value.empty() || value.size() > 70)
      throw InputError("Content-Type: the boundary must be 1 to 70 characters");
    return value;
  }
  throw InputError("Content-Type: multipart/form-data without a boundary");
}

MultipartForm MultipartForm::parse(std::string_view body, std::string_view boundary) {
  const std::string delimiter = "--" + std::string(boundary);
  MultipartForm form;
  // The first delimiter: at the start, or after a preamble and a line end.
  std::size_t at = body.starts_with(delimiter) ? 0 : body.find("\n" + delimiter);
  if (at == std::string_view::npos)
    throw InputError("byte 0: the body does not hold the boundary of its Content-Type");
  if (at != 0) ++at;
  const std::string next = "\n" + delimiter;
  while (true) {
    at += delimiter.size();
    if (body.substr(at, 2) == "--") return form;  // the closing delimiter
    // Transport padding, then the line end.
    while (at < body.size() && (body[at] == ' ' || body[at] == '\t')) ++at;
    if (body.substr(at, 2) == "\r\n") {
      at += 2;
    } else if (body.substr(at, 1) == "\n") {
      at += 1;
    } else {
      throw InputError(fmt::format("byte {}: the boundary is not followed by a line end", at));
    }
    if (form.parts_.size() == kMaxParts)
      throw InputError(fmt::format("byte {}: more than {} parts", at, kMaxParts));
    MultipartPart part;
    bool disposition = false;
    const std::size_t headers_at = at;
    while (true) {
      const auto end = body.find('\n', at);
      if (end == std::string_view::npos || end - headers_at > kMaxHeaderBytes)
        throw InputError(fmt::format("byte {}: a part's headers do not end", headers_at));
      const std::string_view line = trim(body.substr(at, end - at));
      const std::size_t line_at = at;
      at = end + 1;
      if (line.empty()) break;
      read_header(line, line_at, part, disposition);
    }
    if (!disposition)
      throw InputError(fmt::format("byte {}: a part has no Content-Disposition", headers_at));
    const auto end = body.find(next, at);
    if (end == std::string_view::npos)
      throw InputError(fmt::format("byte {}: the body ends inside a part (cut off?)", at));
    part.offset = at;
    part.size = end - at;
    if (part.size > 0 && body[end - 1] == '\r') --part.size;
    form.parts_.push_back(std::move(part));
    at = end + 1;
  }
}

const MultipartPart* MultipartForm::find(std::string_view name) const {
  for (const auto& part : parts_)
    if (part.name == name) return &part;
  return nullptr;
}

}  // namespace zipfab::daemon
