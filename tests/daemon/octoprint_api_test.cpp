// OctoPrintApi: printer.status as OctoPrint's /api/job and /api/printer, field by field.
#include "daemon/octoprint_api.hpp"

#include <gtest/gtest.h>

namespace zipfab::daemon {
namespace {

using nlohmann::json;

json printing_status() {
  return json::parse(R"({"name":"mk4","state":"printing","connected":true,
    "temperatures":{"hotend":{"actual_c":214.5,"target_c":215},"bed":{"actual_c":59.8,"target_c":60}},
    "job":{"id":3,"name":"table-leg","percent":42.5,"eta_s":600,"last_acked_line":1234,
           "status":"printing"}})");
}

TEST(OctoPrintApi, JobAndPrinterOfAPrintingPrinter) {
  const auto job = OctoPrintApi::job(printing_status());
  EXPECT_EQ(job["state"], "Printing");
  EXPECT_EQ(job["job"]["file"]["name"], "table-leg");
  EXPECT_EQ(job["job"]["file"]["origin"], "local");
  EXPECT_EQ(job["progress"]["completion"], 42.5);
  EXPECT_EQ(job["progress"]["printTimeLeft"], 600);
  EXPECT_EQ(job["progress"]["filepos"], 1234);
  const auto printer = OctoPrintApi::printer(printing_status());
  EXPECT_EQ(printer["temperature"]["tool0"]["actual"], 214.5);
  EXPECT_EQ(printer["temperature"]["tool0"]["target"], 215);
  EXPECT_EQ(printer["temperature"]["bed"]["actual"], 59.8);
  EXPECT_EQ(printer["state"]["text"], "Printing");
  EXPECT_EQ(printer["state"]["flags"]["printing"], true);
  EXPECT_EQ(printer["state"]["flags"]["operational"], true);
  EXPECT_EQ(printer["state"]["flags"]["ready"], false);
}

TEST(OctoPrintApi, IdlePausedAndOffline) {
  auto status = printing_status();
  status["state"] = "paused";
  EXPECT_EQ(OctoPrintApi::state_text(status), "Paused");
  EXPECT_EQ(OctoPrintApi::printer(status)["state"]["flags"]["paused"], true);
  status["state"] = "awaiting-bed-clear";
  EXPECT_EQ(OctoPrintApi::state_text(status), "Paused");
  status["state"] = "idle";
  status["job"] = nullptr;
  EXPECT_EQ(OctoPrintApi::state_text(status), "Operational");
  const auto job = OctoPrintApi::job(status);
  EXPECT_TRUE(job["job"]["file"]["name"].is_null());
  EXPECT_TRUE(job["progress"]["completion"].is_null());
  status["state"] = "offline";
  status["connected"] = false;
  EXPECT_EQ(OctoPrintApi::state_text(status), "Offline");
  EXPECT_EQ(OctoPrintApi::printer(status)["state"]["flags"]["closedOrError"], true);
  EXPECT_EQ(OctoPrintApi::state_text(json::object()), "Offline");
  EXPECT_EQ(OctoPrintApi::state_text(json("garbage")), "Offline");
}

}  // namespace
}  // namespace zipfab::daemon
