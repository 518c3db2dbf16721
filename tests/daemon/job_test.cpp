#include "daemon/job.hpp"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "daemon/job_state_machine.hpp"
#include "daemon/utc_time.hpp"

using namespace zipfab::daemon;
using Json = nlohmann::json;

namespace {

const std::vector<JobStatus> kAllStatuses{
    JobStatus::queued, JobStatus::preparing,          JobStatus::ready, JobStatus::printing,
    JobStatus::paused, JobStatus::awaiting_bed_clear, JobStatus::done,  JobStatus::cancelled,
    JobStatus::failed, JobStatus::interrupted};

const double kT0 = 1'800'000'000.0;

// An event as JobJournal::append writes it, `seq` seconds after kT0.
Json event(std::uint64_t seq, const std::string& type, const std::string& state,
           Json fields = Json::object()) {
  fields["seq"] = seq;
  fields["time"] = format_utc_time(kT0 + static_cast<double>(seq));
  fields["job"] = 7;
  fields["event"] = type;
  fields["state"] = state;
  return fields;
}

Json plate_json(int number, std::uint64_t commands, int layers, Json mesh_after = nullptr) {
  const std::string stem = "plate-0" + std::to_string(number);
  return Json{{"number", number},
              {"gcode", stem + ".gcode"},
              {"manifest", stem + ".manifest.json"},
              {"layers", layers},
              {"commands", commands},
              {"mesh_pause_after_layer", mesh_after},
              {"estimated_time_s", 600.5},
              {"filament_g", 3.25}};
}

Json submitted() {
  return event(1, "submitted", "queued",
               {{"printer", "mk4"},
                {"kind", "design"},
                {"input", "box.yaml"},
                {"user", {{"uid", 1000}, {"gid", 1000}, {"pid", 42}, {"name", "ada"}}},
                {"options", {{"mesh", "screen"}, {"material", "pla"}, {"set", Json::array()}}}});
}

}  // namespace

TEST(JobWireStrings, EveryValueRoundTrips) {
  for (auto status : kAllStatuses) EXPECT_EQ(job_status_from(to_string(status)), status);
  EXPECT_EQ(to_string(JobStatus::awaiting_bed_clear), "awaiting-bed-clear");
  EXPECT_EQ(to_string(JobStatus::interrupted), "interrupted");
  for (auto reason : {PauseReason::none, PauseReason::mesh, PauseReason::operator_request,
                      PauseReason::printer_not_responding})
    EXPECT_EQ(pause_reason_from(to_string(reason)), reason);
  EXPECT_EQ(to_string(PauseReason::operator_request), "operator");
  EXPECT_EQ(to_string(PauseReason::printer_not_responding), "printer-not-responding");
  for (auto confirmation :
       {Confirmation::mesh_placed, Confirmation::bed_cleared, Confirmation::resume})
    EXPECT_EQ(confirmation_from(to_string(confirmation)), confirmation);
  EXPECT_EQ(to_string(Confirmation::mesh_placed), "mesh-placed");
  EXPECT_EQ(to_string(Confirmation::bed_cleared), "bed-cleared");
  for (auto kind : {JobKind::design, JobKind::stl, JobKind::gcode})
    EXPECT_EQ(job_kind_from(to_string(kind)), kind);
  EXPECT_EQ(to_string(JobKind::gcode), "gcode");
}

TEST(JobWireStrings, UnknownStringsAreNullopt) {
  EXPECT_EQ(job_status_from("awaiting_bed_clear"), std::nullopt);
  EXPECT_EQ(job_status_from("Queued"), std::nullopt);
  EXPECT_EQ(job_status_from(""), std::nullopt);
  EXPECT_EQ(pause_reason_from("operator_request"), std::nullopt);
  EXPECT_EQ(confirmation_from("mesh_placed"), std::nullopt);
  EXPECT_EQ(job_kind_from("yaml"), std::nullopt);
}

TEST(JobKindForFile, ByExtensionIgnoringCase) {
  EXPECT_EQ(job_kind_for_file("box.yaml"), JobKind::design);
  EXPECT_EQ(job_kind_for_file("box.yml"), JobKind::design);
  EXPECT_EQ(job_kind_for_file("/home/ada/Box.YAML"), JobKind::design);
  EXPECT_EQ(job_kind_for_file("cube.stl"), JobKind::stl);
  EXPECT_EQ(job_kind_for_file("CUBE.STL"), JobKind::stl);
  EXPECT_EQ(job_kind_for_file("part.gcode"), JobKind::gcode);
  EXPECT_EQ(job_kind_for_file("part.gco"), JobKind::gcode);
  EXPECT_EQ(job_kind_for_file("part.g"), JobKind::gcode);
  EXPECT_EQ(job_kind_for_file("part.bgcode"), std::nullopt);
  // Every mesh format geometry::MeshReader reads is a mesh job (kind `stl`).
  EXPECT_EQ(job_kind_for_file("part.3mf"), JobKind::stl);
  EXPECT_EQ(job_kind_for_file("scan.PLY"), JobKind::stl);
  EXPECT_EQ(job_kind_for_file("part.obj"), JobKind::stl);
  EXPECT_EQ(job_kind_for_file("part.off"), JobKind::stl);
  EXPECT_EQ(job_kind_for_file("part.step"), std::nullopt);
  EXPECT_EQ(job_kind_for_file("stl"), std::nullopt);
  EXPECT_EQ(job_kind_for_file("gcode/part"), std::nullopt);
  EXPECT_EQ(job_kind_for_file(""), std::nullopt);
}

TEST(JobStatusHelpers, FinalAndConfirmation) {
  for (auto status : kAllStatuses) {
    const bool expected = status == JobStatus::done || status == JobStatus::cancelled ||
                          status == JobStatus::failed || status == JobStatus::interrupted;
    EXPECT_EQ(is_final(status), expected) << to_string(status);
  }
  EXPECT_EQ(confirmation_needed(JobStatus::paused, PauseReason::mesh), Confirmation::mesh_placed);
  EXPECT_EQ(confirmation_needed(JobStatus::paused, PauseReason::operator_request),
            Confirmation::resume);
  EXPECT_EQ(confirmation_needed(JobStatus::paused, PauseReason::printer_not_responding),
            Confirmation::resume);
  EXPECT_EQ(confirmation_needed(JobStatus::awaiting_bed_clear, PauseReason::none),
            Confirmation::bed_cleared);
  for (auto status : kAllStatuses) {
    if (status != JobStatus::paused && status != JobStatus::awaiting_bed_clear) {
      EXPECT_EQ(confirmation_needed(status, PauseReason::mesh), std::nullopt) << to_string(status);
    }
  }
}

TEST(JobStateMachine, FullMatrix) {
  // Rows: from; columns: to, in kAllStatuses order
  // (queued preparing ready printing paused awaiting done cancelled failed interrupted).
  const std::vector<std::string> expected{
      "0100000110",  // queued (failed: a journal damaged before it was prepared)
      "1010000110",  // preparing
      "0001011110",  // ready (done: nothing to print)
      "0001111111",  // printing
      "0001000111",  // paused
      "0001000110",  // awaiting-bed-clear
      "0000000000",  // done
      "0000000000",  // cancelled
      "0000000000",  // failed
      "0000000000",  // interrupted
  };
  for (std::size_t from = 0; from < kAllStatuses.size(); ++from)
    for (std::size_t to = 0; to < kAllStatuses.size(); ++to)
      EXPECT_EQ(JobStateMachine::allowed(kAllStatuses[from], kAllStatuses[to]),
                expected[from][to] == '1')
          << to_string(kAllStatuses[from]) << " → " << to_string(kAllStatuses[to]);
}

TEST(JobStateMachine, CheckNamesJobAndStates) {
  EXPECT_NO_THROW(JobStateMachine::check(7, JobStatus::paused, JobStatus::printing));
  try {
    JobStateMachine::check(7, JobStatus::printing, JobStatus::queued);
    FAIL() << "no exception";
  } catch (const std::logic_error& error) {
    EXPECT_STREQ(error.what(), "job 7: printing → queued is not a job transition");
  }
}

TEST(PlateInfo, JsonRoundTrip) {
  PlateInfo plate;
  plate.number = 2;
  plate.gcode = "plate-02.gcode";
  plate.manifest = "plate-02.manifest.json";
  plate.layers = 40;
  plate.commands = 12345;
  plate.mesh_pause_after_layer = 3;
  plate.estimated_time_s = 1800.5;
  plate.filament_g = 12.75;
  const Json json = plate.to_json();
  Json expected = plate_json(2, 12345, 40, 3);
  expected["estimated_time_s"] = 1800.5;
  expected["filament_g"] = 12.75;
  EXPECT_EQ(json, expected);
  EXPECT_EQ(json["mesh_pause_after_layer"], 3);
  EXPECT_EQ(json["gcode"], "plate-02.gcode");
  const PlateInfo back = PlateInfo::from_json(json);
  EXPECT_EQ(back.number, 2);
  EXPECT_EQ(back.gcode, "plate-02.gcode");
  EXPECT_EQ(back.manifest, "plate-02.manifest.json");
  EXPECT_EQ(back.layers, 40);
  EXPECT_EQ(back.commands, 12345u);
  EXPECT_EQ(back.mesh_pause_after_layer, 3);
  EXPECT_DOUBLE_EQ(back.estimated_time_s, 1800.5);
  EXPECT_DOUBLE_EQ(back.filament_g, 12.75);
  EXPECT_EQ(PlateInfo::from_json(plate_json(1, 10, 2)).mesh_pause_after_layer, std::nullopt);
}

TEST(UtcTime, FormatsAndParsesMilliseconds) {
  EXPECT_EQ(format_utc_time(0), "1970-01-01T00:00:00.000Z");
  EXPECT_EQ(format_utc_time(1'797'310'862.345), "2026-12-15T05:01:02.345Z");
  EXPECT_NEAR(parse_utc_time("2026-12-15T05:01:02.345Z").value_or(0), 1'797'310'862.345, 1e-6);
  EXPECT_EQ(parse_utc_time("2026-12-15T05:01:02Z"), 1'797'310'862.0);
  for (double t : {kT0, kT0 + 0.001, kT0 + 0.999, kT0 + 59.5})
    EXPECT_EQ(format_utc_time(*parse_utc_time(format_utc_time(t))), format_utc_time(t));
  EXPECT_EQ(parse_utc_time("2026-12-15 05:01:02Z"), std::nullopt);
  EXPECT_EQ(parse_utc_time("2026-12-15T05:01:02.345"), std::nullopt);
  EXPECT_EQ(parse_utc_time("2026-13-15T05:01:02Z"), std::nullopt);
  EXPECT_EQ(parse_utc_time(""), std::nullopt);
}

// A two-plate design through its whole life, checked at each step as job.get reports it.
TEST(JobApply, TwoPlateDesignLifecycle) {
  Job job;
  job.apply(submitted());
  EXPECT_EQ(job.id, 7);
  EXPECT_EQ(job.name, "box");
  EXPECT_EQ(job.printer, "mk4");
  EXPECT_EQ(job.kind, JobKind::design);
  EXPECT_EQ(job.input, "box.yaml");
  EXPECT_EQ(job.submitted_by["name"], "ada");
  EXPECT_EQ(job.options["mesh"], "screen");
  EXPECT_DOUBLE_EQ(job.submitted_at_unix_s, kT0 + 1);
  EXPECT_EQ(job.status, JobStatus::queued);
  EXPECT_EQ(job.last_seq, 1u);

  job.apply(event(2, "preparing", "preparing"));
  job.apply(event(3, "prepared", "preparing",
                  {{"plates", {plate_json(1, 1000, 10, 4), plate_json(2, 2000, 20)}}}));
  ASSERT_EQ(job.plates.size(), 2u);
  EXPECT_EQ(job.plates[0].mesh_pause_after_layer, 4);
  job.apply(event(4, "ready", "ready"));
  job.apply(event(5, "started", "printing", {{"plate", 1}, {"layers", 10}, {"commands", 1000}}));
  EXPECT_EQ(job.plate, 1);
  job.apply(
      event(6, "layer", "printing", {{"plate", 1}, {"layer", 3}, {"layers", 10}, {"line", 400}}));
  EXPECT_EQ(job.last_acked_layer, 3);
  EXPECT_EQ(job.last_acked_line, 400u);

  job.apply(event(7, "paused", "paused",
                  {{"plate", 1},
                   {"reason", "mesh"},
                   {"message", "place the mesh"},
                   {"layer", 4},
                   {"z", 1.2},
                   {"position", {{"x", 10.5}, {"y", 20.25}, {"z", 11.2}, {"e", 123.4}}},
                   {"relative_e", true},
                   {"feed_mm_s", 40.0},
                   {"reheat_c", 215.0},
                   {"marker_line", 555},
                   {"last_acked_line", 550},
                   {"commands_acked", 480}}));
  EXPECT_EQ(job.status, JobStatus::paused);
  ASSERT_TRUE(job.pause.has_value());
  EXPECT_EQ(job.pause->reason, PauseReason::mesh);
  EXPECT_EQ(job.pause->message, "place the mesh");
  EXPECT_EQ(job.pause->layer, 4);
  EXPECT_DOUBLE_EQ(job.pause->marker_z, 1.2);
  EXPECT_DOUBLE_EQ(job.pause->x, 10.5);
  EXPECT_DOUBLE_EQ(job.pause->y, 20.25);
  EXPECT_DOUBLE_EQ(job.pause->z, 11.2);
  EXPECT_DOUBLE_EQ(job.pause->e, 123.4);
  EXPECT_TRUE(job.pause->relative_e);
  EXPECT_DOUBLE_EQ(job.pause->feed_mm_s, 40.0);
  EXPECT_DOUBLE_EQ(job.pause->reheat_c, 215.0);
  EXPECT_EQ(job.pause->marker_line, 555u);
  EXPECT_EQ(job.pause->last_acked_line, 550u);
  EXPECT_DOUBLE_EQ(job.pause->since_unix_s, kT0 + 7);
  EXPECT_DOUBLE_EQ(job.waiting_since_unix_s, kT0 + 7);
  EXPECT_EQ(job.message, "place the mesh");
  EXPECT_EQ(job.last_acked_line, 550u);
  EXPECT_EQ(job.last_acked_layer, 4);
  EXPECT_EQ(job.commands_acked, 480u);

  Json got = job.to_json();
  EXPECT_EQ(got["status"], "paused");
  EXPECT_EQ(got["pause_reason"], "mesh");
  EXPECT_EQ(got["confirm"], "mesh-placed");
  EXPECT_EQ(got["pause"]["position"]["e"], 123.4);
  EXPECT_EQ(got["pause"]["since"], format_utc_time(kT0 + 7));
  EXPECT_EQ(got["progress"]["commands_total"], 1000);
  EXPECT_EQ(got["progress"]["layers"], 10);
  EXPECT_EQ(got["progress"]["percent"], 48.0);

  job.apply(event(8, "confirmed", "paused", {{"kind", "mesh-placed"}, {"plate", 1}}));
  job.apply(event(9, "resumed", "printing", {{"plate", 1}}));
  EXPECT_EQ(job.pause, std::nullopt);
  EXPECT_EQ(job.message, "");
  EXPECT_EQ(job.waiting_since_unix_s, 0);
  EXPECT_EQ(job.to_json()["pause_reason"], nullptr);
  EXPECT_EQ(job.to_json()["pause"], nullptr);
  job.apply(event(10, "resends", "printing", {{"plate", 1}, {"resend_requests", 2}}));
  job.apply(event(11, "plate-done", "printing", {{"plate", 1}}));
  job.apply(event(12, "awaiting-bed-clear", "awaiting-bed-clear", {{"plate", 2}}));
  EXPECT_EQ(job.plate, 2);
  EXPECT_DOUBLE_EQ(job.waiting_since_unix_s, kT0 + 12);
  EXPECT_EQ(job.to_json()["confirm"], "bed-cleared");
  job.apply(event(13, "confirmed", "awaiting-bed-clear", {{"kind", "bed-cleared"}, {"plate", 2}}));
  job.apply(event(14, "started", "printing", {{"plate", 2}, {"layers", 20}, {"commands", 2000}}));
  EXPECT_EQ(job.last_acked_line, 0u);
  EXPECT_EQ(job.last_acked_layer, -1);
  EXPECT_EQ(job.commands_acked, 0u);
  EXPECT_EQ(job.waiting_since_unix_s, 0);
  job.apply(
      event(15, "layer", "printing",
            {{"plate", 2}, {"layer", 7}, {"layers", 20}, {"line", 900}, {"commands_acked", 667}}));
  got = job.to_json();
  EXPECT_EQ(got["plate"], 2);
  EXPECT_EQ(got["plates_total"], 2);
  EXPECT_EQ(got["progress"], (Json{{"last_acked_line", 900},
                                   {"last_acked_layer", 7},
                                   {"commands_acked", 667},
                                   {"commands_total", 2000},
                                   {"layers", 20},
                                   {"percent", 33.3}}));
  job.apply(event(16, "plate-done", "printing", {{"plate", 2}}));
  job.apply(event(17, "done", "done"));
  EXPECT_EQ(job.status, JobStatus::done);
  EXPECT_EQ(job.last_seq, 17u);
  got = job.to_json();
  EXPECT_EQ(got["id"], 7);
  EXPECT_EQ(got["name"], "box");
  EXPECT_EQ(got["printer"], "mk4");
  EXPECT_EQ(got["kind"], "design");
  EXPECT_EQ(got["status"], "done");
  EXPECT_EQ(got["confirm"], nullptr);
  EXPECT_EQ(got["submitted_at"], format_utc_time(kT0 + 1));
  EXPECT_EQ(got["submitted_by"]["uid"], 1000);
  EXPECT_EQ(got["plates"].size(), 2u);
  EXPECT_EQ(got["plates"][1]["gcode"], "plate-02.gcode");
  EXPECT_EQ(got["progress"]["percent"], 100.0);
}

TEST(JobApply, NameGivenAtSubmitWins) {
  Json first = submitted();
  first["name"] = "my box";
  Job job;
  job.apply(first);
  EXPECT_EQ(job.name, "my box");
}

TEST(JobApply, IllegalTransitionThrowsAndLeavesJobAsItWas) {
  Job job;
  job.apply(submitted());
  job.apply(event(2, "preparing", "preparing"));
  try {
    job.apply(event(3, "started", "printing", {{"plate", 1}}));
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(),
                 "job 7: journal event 3 (started): preparing → printing is not a job transition");
  }
  EXPECT_EQ(job.status, JobStatus::preparing);
  EXPECT_EQ(job.plate, 0);
  EXPECT_EQ(job.last_seq, 2u);
}

TEST(JobApply, FinalStatesAcceptNoTransition) {
  Job job;
  job.apply(submitted());
  job.apply(event(2, "cancelled", "cancelled", {{"user", {{"name", "ada"}}}}));
  EXPECT_EQ(job.message, "cancelled by ada");
  EXPECT_THROW(job.apply(event(3, "preparing", "preparing")), std::runtime_error);
}

TEST(JobApply, BadEventsNameTheProblem) {
  Job job;
  job.apply(submitted());
  auto message_of = [&](const Json& bad) {
    try {
      job.apply(bad);
    } catch (const std::runtime_error& error) {
      return std::string(error.what());
    }
    return std::string("no exception");
  };
  Json no_state = event(2, "preparing", "preparing");
  no_state.erase("state");
  EXPECT_EQ(message_of(no_state), "job 7: journal event 2 (preparing): has no \"state\"");
  EXPECT_EQ(message_of(event(2, "preparing", "thinking")),
            "job 7: journal event 2 (preparing): unknown state 'thinking'");
  job.apply(event(2, "preparing", "preparing"));
  job.apply(event(3, "ready", "ready"));
  job.apply(event(4, "started", "printing", {{"plate", 1}}));
  EXPECT_EQ(message_of(event(5, "paused", "paused", {{"reason", "bored"}})),
            "job 7: journal event 5 (paused): unknown pause reason 'bored'");
  const std::string type_error = message_of(event(5, "paused", "paused", {{"reason", 3}}));
  EXPECT_TRUE(type_error.starts_with("job 7: journal event 5 (paused): [json.exception.type_error"))
      << type_error;
  EXPECT_EQ(job.status, JobStatus::printing);
}

TEST(JobApply, UnknownEventTypesAreIgnored) {
  Job job;
  job.apply(submitted());
  job.apply(event(2, "sparkles", "done", {{"plate", 9}}));
  EXPECT_EQ(job.status, JobStatus::queued);
  EXPECT_EQ(job.plate, 0);
  EXPECT_EQ(job.last_seq, 2u);
}

TEST(JobApply, OperatorPauseThenInterrupted) {
  Job job;
  job.apply(submitted());
  job.apply(event(2, "preparing", "preparing"));
  job.apply(event(3, "prepared", "preparing", {{"plates", {plate_json(1, 3, 1)}}}));
  job.apply(event(4, "ready", "ready"));
  job.apply(event(5, "started", "printing", {{"plate", 1}}));
  job.apply(event(6, "paused", "paused",
                  {{"plate", 1},
                   {"reason", "operator"},
                   {"message", "paused by ada"},
                   {"layer", 0},
                   {"marker_line", 0},
                   {"last_acked_line", 2}}));
  EXPECT_EQ(job.to_json()["confirm"], "resume");
  EXPECT_EQ(job.to_json()["pause_reason"], "operator");
  job.apply(event(7, "interrupted", "interrupted",
                  {{"message", "the printer went away"},
                   {"plate", 1},
                   {"last_acked_line", 2},
                   {"last_acked_layer", 0}}));
  EXPECT_EQ(job.status, JobStatus::interrupted);
  EXPECT_EQ(job.message, "the printer went away");
  EXPECT_EQ(job.pause, std::nullopt);
  EXPECT_EQ(job.last_acked_line, 2u);
  EXPECT_EQ(job.last_acked_layer, 0);
}

TEST(JobApply, RequeuedDropsThePlates) {
  Job job;
  job.apply(submitted());
  job.apply(event(2, "preparing", "preparing"));
  job.apply(event(3, "prepared", "preparing", {{"plates", {plate_json(1, 3, 1)}}}));
  job.apply(event(4, "requeued", "queued", {{"message", "zipfabd restarted while preparing"}}));
  EXPECT_EQ(job.status, JobStatus::queued);
  EXPECT_TRUE(job.plates.empty());
  EXPECT_EQ(job.message, "zipfabd restarted while preparing");
}

TEST(JobApply, WaitingForThePrinterSaysWhyUntilThePlateStarts) {
  Job job;
  job.apply(submitted());
  job.apply(event(2, "preparing", "preparing"));
  job.apply(event(3, "prepared", "ready", {{"plates", {plate_json(1, 3, 1)}}}));
  job.apply(
      event(4, "waiting-for-printer", "ready",
            {{"plate", 1}, {"message", "printer mk4 is offline: /dev/ttyACM0: cannot open"}}));
  EXPECT_EQ(job.status, JobStatus::ready);
  EXPECT_EQ(job.message, "printer mk4 is offline: /dev/ttyACM0: cannot open");
  EXPECT_EQ(job.last_seq, 4u);
  job.apply(event(5, "started", "printing", {{"plate", 1}, {"layers", 1}, {"commands", 3}}));
  EXPECT_EQ(job.status, JobStatus::printing);
  EXPECT_EQ(job.message, "");
}

TEST(JobToJson, FreshJobHasNullsWhereNothingIsKnown) {
  Job job;
  const Json got = job.to_json();
  EXPECT_EQ(got["pause_reason"], nullptr);
  EXPECT_EQ(got["pause"], nullptr);
  EXPECT_EQ(got["submitted_at"], nullptr);
  EXPECT_EQ(got["plates"], Json::array());
  EXPECT_EQ(got["plate"], 0);
  EXPECT_EQ(got["progress"]["percent"], 0.0);
  EXPECT_EQ(got["progress"]["commands_total"], 0);
  EXPECT_EQ(got["progress"]["last_acked_layer"], -1);
}

TEST(JobToJson, PercentIsOfTheCurrentPlateInTenthsRoundedDown) {
  Job job;
  job.status = JobStatus::printing;
  job.plates = {PlateInfo::from_json(plate_json(1, 5, 1)),
                PlateInfo::from_json(plate_json(2, 2000, 20))};
  job.plate = 2;
  const auto percent_at = [&](std::uint64_t acked) {
    job.commands_acked = acked;
    return job.to_json()["progress"]["percent"].get<double>();
  };
  EXPECT_EQ(percent_at(0), 0.0);
  EXPECT_EQ(percent_at(6), 0.3);
  EXPECT_EQ(percent_at(14), 0.7);
  EXPECT_EQ(percent_at(1000), 50.0);
  EXPECT_EQ(percent_at(1999), 99.9);
  EXPECT_EQ(percent_at(2000), 100.0);
  EXPECT_EQ(percent_at(2500), 100.0) << "never above 100";
  EXPECT_EQ(job.to_json()["progress"]["commands_total"], 2000);
  job.plate = 3;  // no such plate
  EXPECT_EQ(percent_at(5), 0.0);
  EXPECT_EQ(job.to_json()["progress"]["commands_total"], 0);
}

TEST(JobApply, MalformedEnvelopeIsNamedNotCrashed) {
  Job job;
  job.id = 3;
  try {
    job.apply(Json::array());
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(), "job 3: a journal event that is not an object");
  }
  Json odd = event(2, "started", "printing");
  odd["seq"] = "two";
  try {
    job.apply(odd);
    FAIL() << "no exception";
  } catch (const std::runtime_error& error) {
    EXPECT_STREQ(error.what(),
                 "job 3: journal event 0 (started): queued → printing is not a job transition");
  }
}

// Found by fuzz_journal: a number out of the field's range (a plate of 1e300) reached a float to
// int conversion whose result is undefined. Now it is a refused event, naming the key.
TEST(JobApply, NumbersOutOfTheirFieldsRangeAreRefusedNamingTheKey) {
  const auto submitted =
      Json{{"seq", 1u},        {"job", 3},        {"event", "submitted"}, {"state", "queued"},
           {"printer", "mk4"}, {"kind", "gcode"}, {"input", "a.gcode"}};
  for (const Json& bad :
       {Json(1e300), Json(-1e300), Json(2.5), Json(4294967296LL), Json(18446744073709551615ull)}) {
    Job job;
    job.apply(submitted);
    const Json event = {{"seq", 2u}, {"event", "layer"}, {"state", "queued"}, {"plate", bad}};
    try {
      job.apply(event);
      ADD_FAILURE() << "accepted plate " << bad.dump();
    } catch (const std::runtime_error& error) {
      EXPECT_NE(std::string(error.what()).find("plate: " + bad.dump() + " is not a whole number"),
                std::string::npos)
          << error.what();
    }
    EXPECT_EQ(job.last_seq, 1u) << "a refused event leaves the job as it was";
  }
}

TEST(JobApply, AnOldPreparedEventWithoutArtifactsStillGivesThePlates) {
  // As zipfabd wrote it before design kinds: plates with their G-code, nothing else.
  const Json old = Json::parse(
      R"({"seq":3,"time":"2026-12-15T05:01:02.345Z","job":7,"event":"prepared","state":"ready",
          "plates":[{"number":1,"gcode":"plates/plate-1.gcode","manifest":"plates/plate-1.manifest.json",
                     "layers":20,"commands":9876,"mesh_pause_after_layer":2,
                     "estimated_time_s":3240.0,"filament_g":11.2}]})");
  Job job;
  job.apply(submitted());
  job.apply(event(2, "preparing", "preparing"));
  job.apply(old);
  EXPECT_EQ(job.status, JobStatus::ready);
  ASSERT_EQ(job.plates.size(), 1u);
  EXPECT_EQ(job.plates[0].gcode, "plates/plate-1.gcode");
  EXPECT_EQ(job.plates[0].commands, 9876u);
  EXPECT_EQ(job.plates[0].mesh_pause_after_layer, 2);
  EXPECT_TRUE(job.artifacts.empty());
  EXPECT_EQ(job.to_json()["artifacts"], Json::array());
  EXPECT_EQ(job.to_json()["artifacts_dir"], "");
}

TEST(JobApply, ADesignWithOnlyArtifactsIsDoneAfterItsPreparedEvent) {
  Job job;
  job.apply(submitted());
  job.apply(event(2, "preparing", "preparing"));
  job.apply(event(3, "prepared", "ready",
                  {{"plates", Json::array()},
                   {"artifacts",
                    {{{"file", "plates/sheet-1.dxf"}, {"role", "cut-sheet"}, {"description", "x"}},
                     {{"file", "plates/boxes.csv"}, {"role", "cut-list"}, {"description", "y"}}}},
                   {"artifacts_dir", "/var/lib/zipfab/jobs/000007/plates"}}));
  ASSERT_EQ(job.artifacts.size(), 2u);
  EXPECT_EQ(job.artifacts[0].file, "plates/sheet-1.dxf");
  EXPECT_EQ(job.artifacts[1].role, "cut-list");
  job.apply(
      event(4, "done", "done",
            {{"message", "nothing to print; 2 artifacts in /var/lib/zipfab/jobs/000007/plates"}}));
  EXPECT_EQ(job.status, JobStatus::done);
  const Json json = job.to_json();
  EXPECT_EQ(json["artifacts"].size(), 2u);
  EXPECT_EQ(json["artifacts"][0]["description"], "x");
  EXPECT_EQ(json["artifacts_dir"], "/var/lib/zipfab/jobs/000007/plates");
  EXPECT_EQ(json["plates_total"], 0);
  EXPECT_EQ(json["progress"]["percent"], 100);
  // A requeue forgets them with the plates.
  Job again;
  again.apply(submitted());
  again.apply(event(2, "preparing", "preparing"));
  again.apply(event(3, "prepared", "preparing",
                    {{"plates", Json::array()},
                     {"artifacts", {{{"file", "plates/a.csv"}, {"role", "cut-list"}}}}}));
  again.apply(event(4, "requeued", "queued"));
  EXPECT_TRUE(again.artifacts.empty());
}
