// `zipfab api-key create|list|revoke` as the administrator runs it beside zipfabd: the key
// printed once, its hash in the key file under the configuration's state_dir, and bad requests
// exit 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "printer/print_hash.hpp"
#include "tests/integration/cli_runner.hpp"

using namespace zipfab::test;
using ::testing::HasSubstr;
using ::testing::MatchesRegex;

namespace {

TEST(ApiKeyCli, CreateListRevoke) {
  const auto dir = fresh_dir("api-key-cli");
  const auto config = dir / "zipfabd.yaml";
  std::ofstream(config) << "state_dir: " << dir.string()
                        << "\nprinters:\n  - {name: sim, port: sim, profile: generic-marlin, "
                           "material: pla}\n";
  const std::string with = " --config " + config.string();
  const auto made = run_zipfab("api-key create phone" + with);
  ASSERT_EQ(made.exit_code, 0) << made.err;
  EXPECT_THAT(made.out, MatchesRegex("zfk_[0-9a-f]{64}\n"));
  EXPECT_THAT(made.err, HasSubstr("it is shown only now"));
  const std::string key = made.out.substr(0, made.out.size() - 1);
  const std::string hash = zipfab::printer::Sha256::hex(key);
  EXPECT_NE(read_text(dir / "api-keys").find("phone " + hash), std::string::npos);

  const auto again = run_zipfab("api-key create phone" + with);
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_THAT(again.err, HasSubstr("has a key already"));
  const auto listed = run_zipfab("api-key list" + with);
  ASSERT_EQ(listed.exit_code, 0) << listed.err;
  EXPECT_THAT(listed.out, HasSubstr("phone"));
  EXPECT_EQ(listed.out.find(key.substr(4)), std::string::npos);
  ASSERT_EQ(run_zipfab("api-key revoke phone" + with).exit_code, 0);
  EXPECT_EQ(read_text(dir / "api-keys").find(hash), std::string::npos);
  const auto gone = run_zipfab("api-key revoke phone" + with);
  EXPECT_EQ(gone.exit_code, 2);
  EXPECT_THAT(gone.err, HasSubstr("no key named 'phone'"));
}

}  // namespace
