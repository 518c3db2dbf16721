// DesignKindRegistry: the built-in kinds, one name each, and the known names in messages.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "geometry/design_file.hpp"
#include "geometry/structcurve/structcurve_kind.hpp"

namespace zipfab::geometry {
namespace {

TEST(DesignKindRegistry, TheInstalledKindsIncludeStructCurveOnce) {
  const auto& kinds = DesignKindRegistry::installed();
  ASSERT_NE(kinds.find("structcurve"), nullptr);
  EXPECT_EQ(kinds.find("structcurve")->name(), "structcurve");
  EXPECT_EQ(kinds.find("no-such-kind"), nullptr);
  const auto names = kinds.names();
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  EXPECT_EQ(std::count(names.begin(), names.end(), "structcurve"), 1);
}

TEST(DesignKindRegistry, ANameIsTakenOnce) {
  DesignKindRegistry kinds;
  kinds.add(std::make_unique<structcurve::StructCurveKind>());
  EXPECT_THROW(kinds.add(std::make_unique<structcurve::StructCurveKind>()), std::logic_error);
  EXPECT_EQ(kinds.names_text(), "structcurve");
}

TEST(DesignKindRegistry, AnUnknownKindNamesTheKnownOnesOfTheRegistryUsed) {
  const DesignKindRegistry none;
  try {
    DesignFile::parse("zipfab: 1\nkind: structcurve\nname: x\n", "k.yaml", none);
    FAIL() << "parsed a kind the registry does not have";
  } catch (const DesignError& error) {
    EXPECT_STREQ(error.what(), "k.yaml:2: kind: unknown kind 'structcurve' (known: )");
  }
}

}  // namespace
}  // namespace zipfab::geometry
