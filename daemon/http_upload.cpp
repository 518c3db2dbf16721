// HttpServerState::upload: POST /api/files/local as OctoPrint takes it from PrusaSlicer and Cura
// (multipart: file, print, path) and from the page (printer, mesh): the file is kept under
// <state_dir>/uploads/ and, with print=true, submitted as a job (docs/web.md).
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <fstream>

#include "core/excerpt.hpp"
#include "core/input_error.hpp"
#include "daemon/api_key_store.hpp"
#include "daemon/http_server_state.hpp"
#include "daemon/multipart_form.hpp"
#include "daemon/rpc_error.hpp"

namespace zipfab::daemon {

namespace {

using namespace web;

// The body file, mapped read-only for as long as it is parsed and copied.
class MappedFile {
 public:
  explicit MappedFile(const std::filesystem::path& file) {
    fd_ = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    struct stat info {};
    if (fd_ < 0 || ::fstat(fd_, &info) != 0) throw std::runtime_error("cannot read the upload");
    size_ = static_cast<std::size_t>(info.st_size);
    if (size_ == 0) return;
    data_ = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
    if (data_ == MAP_FAILED) throw std::runtime_error("cannot map the upload");
  }
  ~MappedFile() {
    if (data_ != nullptr && data_ != MAP_FAILED) ::munmap(data_, size_);
    if (fd_ >= 0) ::close(fd_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view view() const {
    return size_ == 0 ? std::string_view()
                      : std::string_view(static_cast<const char*>(data_), size_);
  }

 private:
  int fd_ = -1;
  void* data_ = nullptr;
  std::size_t size_ = 0;
};

bool known_extension(const std::string& name) {
  const auto dot = name.rfind('.');
  if (dot == std::string::npos) return false;
  std::string ext = name.substr(dot + 1);
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* known : {"gcode", "gco", "g", "yaml", "yml", "stl", "3mf", "obj", "off", "ply"})
    if (ext == known) return true;
  return false;
}

// Why `name` is not a file name zipfab keeps, or "".
std::string bad_name(const std::string& name) {
  if (name.empty()) return "the file has no name";
  if (name.size() > 200) return "the name is longer than 200 bytes";
  if (name == "." || name == ".." || name.find("..") != std::string::npos)
    return "'..' is not allowed in a name";
  for (unsigned char c : name)
    if (c < 0x20 || c == 0x7f || c == '/' || c == '\\' || c == ':')
      return "a name may not hold '/', '\\', ':' or control characters";
  if (name.front() == '.' || name.front() == '-') return "a name may not start with '.' or '-'";
  if (!known_extension(name))
    return "not a file zipfab prints (.gcode, .gco, .g, .yaml, .yml, .stl, .3mf, .obj, .off, .ply)";
  return {};
}

std::string text_field(const MultipartForm& form, std::string_view body, const char* name) {
  const auto* part = form.find(name);
  if (part == nullptr) return {};
  std::string text(body.substr(part->offset, std::min<std::size_t>(part->size, 4096)));
  while (!text.empty() && (text.back() == '\r' || text.back() == '\n' || text.back() == ' '))
    text.pop_back();
  return text;
}

// Writes the part to `target` through a temporary file beside it: never half a file.
void keep_file(std::string_view bytes, const std::filesystem::path& target) {
  const auto temporary = target.parent_path() / (".part-" + ApiKeyStore::random_hex(8));
  {
    std::ofstream out(temporary, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    if (!out.flush()) {
      std::error_code ignored;
      std::filesystem::remove(temporary, ignored);
      throw std::runtime_error("cannot write " + target.string());
    }
  }
  std::filesystem::rename(temporary, target);
}

}  // namespace

Response detail::HttpServerState::upload(const Header& header, const WebClient& client,
                                         const std::filesystem::path& body_file) {
  const unsigned version = header.version();
  const bool keep = keeps_alive(header);
  const auto bad = [&](const std::string& why) {
    return error_response(http::status::bad_request, why, version, keep);
  };
  std::string printer = query_parameter(sv(header.target()), "printer");
  if (const auto target = target_path(sv(header.target())); target.starts_with("/printers/"))
    printer = target.substr(10, target.find('/', 10) - 10);
  try {
    const MappedFile mapped(body_file);
    const auto body = mapped.view();
    const auto form = MultipartForm::parse(
        body, MultipartForm::boundary_of(sv(header[http::field::content_type])));
    const auto* file = form.find("file");
    if (file == nullptr || !file->filename) return bad("no file field (multipart \"file\")");
    // Refused, not repaired: a slicer never sends such a name, an attacker does.
    if (const auto why = bad_name(*file->filename); !why.empty())
      return bad(fmt::format("file name '{}': {}", excerpt(*file->filename), why));
    const std::string& name = *file->filename;
    if (const auto folder = text_field(form, body, "path"); folder.find("..") != std::string::npos)
      return bad(fmt::format("path '{}': '..' is not allowed", excerpt(folder)));
    if (const auto chosen = text_field(form, body, "printer"); !chosen.empty()) printer = chosen;
    const std::string print = text_field(form, body, "print");
    const std::string mesh = text_field(form, body, "mesh");

    const auto uploads = options.state_dir / "uploads";
    const auto target = uploads / name;
    keep_file(body.substr(file->offset, file->size), target);
    spdlog::info("http: {} uploaded {} ({} bytes)", client.name, name, file->size);
    nlohmann::json reply = {{"done", true},
                            {"files",
                             {{"local",
                               {{"name", name},
                                {"path", name},
                                {"origin", "local"},
                                {"refs", {{"resource", "/api/files/local/" + name}}}}}}}};
    if (print == "true" || print == "1" || print == "yes") {
      nlohmann::json params = {{"path", target.string()}, {"slicer_pause", true}};
      if (!printer.empty()) params["printer"] = printer;
      if (!mesh.empty()) params["mesh"] = mesh;
      reply["zipfab"] = call(client, "job.submit", params);
    }
    return json_response(http::status::created, reply, version, keep);
  } catch (const InputError& error) {
    return bad(fmt::format("upload: {}", error.what()));
  } catch (const RpcError& error) {
    return error_response(
        error.code() == rpc_code::not_found ? http::status::not_found : http::status::bad_request,
        error.what(), version, keep);
  }
}

}  // namespace zipfab::daemon
