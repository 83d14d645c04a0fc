// diagnostics.csv (restart truncation), run.json encoding and atomic text files.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "io/io_test_support.hpp"
#include "io/text_outputs.hpp"

namespace spsph::io {
namespace {

using test::read_text;
using test::ScratchDirectory;

const std::vector<std::string> columns{"time", "step", "dt", "total_energy", "particles"};

std::vector<double> row(std::int64_t step) {
  return {0.1 * static_cast<double>(step), static_cast<double>(step), 0.1, 1.0 / 3.0, 400.0};
}

TEST(Diagnostics, WritesHeaderAndExactRowsWithIntegerStepAndParticles) {
  const ScratchDirectory scratch;
  const std::string path = scratch.file("diagnostics.csv");
  {
    DiagnosticsWriter writer(path, columns, 0, false);
    writer.write_row(row(3));
    writer.flush();
  }
  EXPECT_EQ(read_text(path),
            "time,step,dt,total_energy,particles\n"
            "0.30000000000000004,3,0.10000000000000001,0.33333333333333331,400\n");
}

TEST(Diagnostics, RestartKeepsRowsUpToTheCheckpointStepAndMatchesAnUninterruptedRun) {
  const ScratchDirectory scratch;
  const std::string uninterrupted = scratch.file("uninterrupted.csv");
  const std::string restarted = scratch.file("restarted.csv");
  {
    DiagnosticsWriter writer(uninterrupted, columns, 0, false);
    for (std::int64_t step = 0; step <= 6; ++step) writer.write_row(row(step));
  }
  {
    // The interrupted run got to step 4 after its checkpoint at step 2, and its last row was cut short.
    DiagnosticsWriter writer(restarted, columns, 0, false);
    for (std::int64_t step = 0; step <= 4; ++step) writer.write_row(row(step));
  }
  {
    std::ofstream partial(restarted, std::ios::app);
    partial << "0.5,5,0.1";
  }
  {
    DiagnosticsWriter writer(restarted, columns, 2, true);
    writer.flush();
    EXPECT_EQ(read_text(restarted).size(), read_text(uninterrupted).find("0.30000000000000004,3"));
    for (std::int64_t step = 3; step <= 6; ++step) writer.write_row(row(step));
  }
  EXPECT_EQ(read_text(restarted), read_text(uninterrupted));
  EXPECT_FALSE(std::filesystem::exists(restarted + ".tmp"));
}

TEST(Diagnostics, RestartWithoutAFileStartsOneAndWithoutRestartTruncates) {
  const ScratchDirectory scratch;
  const std::string path = scratch.file("diagnostics.csv");
  {
    DiagnosticsWriter writer(path, columns, 10, true);
    writer.write_row(row(11));
  }
  { DiagnosticsWriter writer(path, columns, 0, false); }
  EXPECT_EQ(read_text(path), "time,step,dt,total_energy,particles\n");
}

TEST(Diagnostics, RestartWithOtherColumnsIsAnInputError) {
  const ScratchDirectory scratch;
  const std::string path = scratch.file("diagnostics.csv");
  { DiagnosticsWriter writer(path, {"time", "step"}, 0, false); }
  EXPECT_THROW(DiagnosticsWriter(path, columns, 0, true), InputError);
}

TEST(Diagnostics, RowOfWrongLengthIsRejected) {
  const ScratchDirectory scratch;
  DiagnosticsWriter writer(scratch.file("diagnostics.csv"), columns, 0, false);
  EXPECT_THROW(writer.write_row({1.0, 2.0}), std::invalid_argument);
}

TEST(Diagnostics, UnwritablePathIsAnOutputError) {
  const ScratchDirectory scratch;
  EXPECT_THROW(DiagnosticsWriter((scratch.path() / "no" / "diagnostics.csv").string(), columns, 0, false),
               OutputError);
}

TEST(Json, EscapesStringsAndWritesExactOrNullNumbers) {
  JsonObject json;
  json.add("scene", std::string("quote \" backslash \\ newline \n tab \t bell \x07 caf\xc3\xa9"))
      .add("time", 0.1)
      .add("steps", std::int64_t{9007199254740993})
      .add("nan", std::numeric_limits<double>::quiet_NaN())
      .add("inf", -std::numeric_limits<double>::infinity());
  EXPECT_EQ(json.str(),
            "{\"scene\":\"quote \\\" backslash \\\\ newline \\n tab \\t bell \\u0007 caf\xc3\xa9\","
            "\"time\":0.10000000000000001,\"steps\":9007199254740993,\"nan\":null,\"inf\":null}");
}

TEST(Json, PrettyPrintsNestedObjectsWithIndentation) {
  JsonObject parameters;
  parameters.add("method", std::string("spsph")).add("eta", 1.5);
  JsonObject json;
  json.add("parameters", parameters).add("empty", JsonObject{}).add("note", std::string("a, {b}: \"c\""));
  EXPECT_EQ(json.str(2),
            "{\n"
            "  \"parameters\": {\n"
            "    \"method\": \"spsph\",\n"
            "    \"eta\": 1.5\n"
            "  },\n"
            "  \"empty\": {},\n"
            "  \"note\": \"a, {b}: \\\"c\\\"\"\n"
            "}");
}

TEST(AtomicFile, ReplacesTheFileAndLeavesNoTemporary) {
  const ScratchDirectory scratch;
  const std::string path = scratch.file("run.json");
  write_file_atomically(path, "first");
  write_file_atomically(path, "second\n");
  EXPECT_EQ(read_text(path), "second\n");
  EXPECT_FALSE(std::filesystem::exists(path + ".tmp"));
}

TEST(AtomicFile, FailureNamesThePath) {
  const ScratchDirectory scratch;
  const std::string path = (scratch.path() / "missing" / "run.json").string();
  try {
    write_file_atomically(path, "text");
    FAIL() << "expected OutputError";
  } catch (const OutputError& error) {
    EXPECT_NE(std::string(error.what()).find(path), std::string::npos) << error.what();
  }
}

}  // namespace
}  // namespace spsph::io
