#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/input_error.hpp"
#include "printer/print_hash.hpp"

namespace zipfab::printer {
namespace {

// FIPS 180-2 appendix B test vectors.
TEST(Sha256, KnownVectors) {
  EXPECT_EQ(Sha256::hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(Sha256::hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256::hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(Sha256::hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, ChunkingDoesNotMatter) {
  std::string message;
  for (int i = 0; i < 200; ++i) message += static_cast<char>(i * 7 + 3);
  const std::string whole = Sha256::hex(message);
  for (std::size_t split = 0; split <= message.size(); ++split) {
    Sha256 hash;
    hash.update(std::string_view(message).substr(0, split));
    hash.update(std::string_view(message).substr(split));
    ASSERT_EQ(hash.finish_hex(), whole) << "split at " << split;
  }
}

TEST(Sha256, FileHashEqualsContentHash) {
  const auto path = std::filesystem::temp_directory_path() / "zipfab_sha256_test.bin";
  std::string content(70000, 'x');
  content[12345] = '\0';
  std::ofstream(path, std::ios::binary) << content;
  EXPECT_EQ(Sha256::file_hex(path), Sha256::hex(content));
  std::filesystem::remove(path);
  EXPECT_THROW(Sha256::file_hex(path), InputError);
}

}  // namespace
}  // namespace zipfab::printer
