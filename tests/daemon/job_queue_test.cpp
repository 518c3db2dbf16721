#include "daemon/job_queue.hpp"

#include <gtest/gtest.h>

#include <string>

using namespace zipfab::daemon;

namespace {

JobEntry entry_of(const std::string& printer, JobStatus status) {
  JobEntry entry;
  entry.job.printer = printer;
  entry.job.status = status;
  return entry;
}

}  // namespace

TEST(JobQueue, NumbersNewJobsAfterEveryJobItHolds) {
  JobQueue queue;
  EXPECT_EQ(queue.take_id(), 1);
  queue.note_id(7);  // a recovered directory, whether or not its journal loads
  EXPECT_EQ(queue.take_id(), 8);
  queue.add(12, entry_of("mk4", JobStatus::done));
  EXPECT_EQ(queue.take_id(), 13);
  EXPECT_EQ(queue.size(), 1U);
}

TEST(JobQueue, APrinterTakesItsOldestReadyJobAndHoldsOneActiveJob) {
  JobQueue queue;
  queue.add(1, entry_of("mk4", JobStatus::done));
  queue.add(2, entry_of("ender", JobStatus::ready));
  queue.add(3, entry_of("mk4", JobStatus::preparing));
  queue.add(4, entry_of("mk4", JobStatus::ready));
  queue.add(5, entry_of("mk4", JobStatus::ready));
  ASSERT_NE(queue.oldest_ready("mk4"), nullptr);
  EXPECT_EQ(queue.oldest_ready("mk4"), queue.find(4));
  EXPECT_EQ(queue.oldest_ready("ender"), queue.find(2));
  EXPECT_EQ(queue.oldest_ready("voron"), nullptr);
  EXPECT_EQ(queue.active("mk4"), nullptr);
  // Printing, paused and awaiting a bed clear each hold the printer.
  for (const auto status :
       {JobStatus::printing, JobStatus::paused, JobStatus::awaiting_bed_clear}) {
    queue.find(4)->job.status = status;
    EXPECT_EQ(queue.active("mk4"), queue.find(4)) << to_string(status);
    EXPECT_EQ(queue.active("ender"), nullptr);
    EXPECT_EQ(queue.oldest_ready("mk4"), queue.find(5));
  }
  queue.find(4)->job.status = JobStatus::done;
  EXPECT_EQ(queue.active("mk4"), nullptr);
}

TEST(JobQueue, FinishedJobsTakeNoPrinterEvents) {
  JobQueue queue;
  queue.add(1, entry_of("mk4", JobStatus::printing));
  queue.add(2, entry_of("mk4", JobStatus::cancelled));
  EXPECT_EQ(queue.unfinished(1), queue.find(1));
  EXPECT_EQ(queue.unfinished(2), nullptr);
  EXPECT_NE(queue.find(2), nullptr);
  EXPECT_EQ(queue.find(3), nullptr);
  EXPECT_EQ(queue.unfinished(3), nullptr);
}

TEST(JobQueue, SaysWhenAPlateStreamsOrAJobWaitsForItsPrinter) {
  JobQueue queue;
  auto& ready = queue.add(1, entry_of("mk4", JobStatus::ready));
  auto& printing = queue.add(2, entry_of("ender", JobStatus::printing));
  EXPECT_FALSE(queue.any_waiting_for_printer());
  EXPECT_FALSE(queue.any_streaming());
  ready.waiting_for_printer = "/dev/ttyACM0: no such file";
  printing.streaming = true;
  EXPECT_TRUE(queue.any_waiting_for_printer());
  EXPECT_TRUE(queue.any_streaming());
  printing.job.status = JobStatus::paused;  // parked: the stop need not wait for it
  EXPECT_FALSE(queue.any_streaming());
}
