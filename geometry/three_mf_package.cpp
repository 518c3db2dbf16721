#include "geometry/three_mf_package.hpp"

#include <zip.h>

#include <memory>
#include <regex>

namespace zipfab::geometry {

namespace {

constexpr const char* rels_name = "_rels/.rels";
constexpr zip_uint64_t max_rels_bytes = 1 << 20;  // a real one is a few hundred bytes

struct ZipCloser {
  void operator()(zip_t* archive) const { zip_discard(archive); }
};
using Archive = std::unique_ptr<zip_t, ZipCloser>;

// The text of an entry, or "" when it is missing or too large to be a relationships file.
std::string entry_text(zip_t* archive, zip_int64_t index) {
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_stat_index(archive, static_cast<zip_uint64_t>(index), 0, &stat) != 0 ||
      !(stat.valid & ZIP_STAT_SIZE) || stat.size > max_rels_bytes)
    return "";
  zip_file_t* file = zip_fopen_index(archive, static_cast<zip_uint64_t>(index), 0);
  if (file == nullptr) return "";
  std::string text(stat.size, '\0');
  const zip_int64_t read = zip_fread(file, text.data(), stat.size);
  zip_fclose(file);
  if (read < 0) return "";
  text.resize(static_cast<std::size_t>(read));
  return text;
}

// `text` without the <Relationship .../> elements whose Target names no entry of `archive`.
std::string without_missing(zip_t* archive, const std::string& text,
                            std::vector<std::string>& dropped) {
  static const std::regex element(R"(<Relationship\b[^>]*?/>)");
  static const std::regex target(R"re(\bTarget\s*=\s*"([^"]*)")re");
  std::string out;
  auto last = text.cbegin();
  for (std::sregex_iterator it(text.cbegin(), text.cend(), element), end; it != end; ++it) {
    const std::string tag = it->str();
    std::smatch found;
    if (!std::regex_search(tag, found, target)) continue;
    std::string name = found[1].str();
    if (!name.empty() && name.front() == '/') name.erase(0, 1);
    if (zip_name_locate(archive, name.c_str(), 0) >= 0) continue;
    out.append(last, (*it)[0].first);
    last = (*it)[0].second;
    dropped.push_back("/" + name);
  }
  out.append(last, text.cend());
  return out;
}

}  // namespace

std::vector<std::string> ThreeMfPackage::drop_missing_relationships(
    const std::filesystem::path& path, const std::filesystem::path& mended) {
  std::vector<std::string> dropped;
  std::error_code error;
  std::filesystem::copy_file(path, mended, std::filesystem::copy_options::overwrite_existing,
                             error);
  if (error) return {};
  int code = 0;
  Archive archive(zip_open(mended.c_str(), 0, &code));
  if (!archive) return {};
  const zip_int64_t index = zip_name_locate(archive.get(), rels_name, 0);
  if (index < 0) return {};
  const std::string text = entry_text(archive.get(), index);
  // Owned by libzip from zip_source_buffer until the archive is written.
  auto fixed = std::make_unique<std::string>(without_missing(archive.get(), text, dropped));
  if (dropped.empty()) return {};
  zip_source_t* source = zip_source_buffer(archive.get(), fixed->data(), fixed->size(), 0);
  if (source == nullptr) return {};
  if (zip_file_replace(archive.get(), static_cast<zip_uint64_t>(index), source, 0) != 0) {
    zip_source_free(source);
    return {};
  }
  if (zip_close(archive.get()) != 0) return {};
  archive.release();  // zip_close freed it
  return dropped;
}

}  // namespace zipfab::geometry
