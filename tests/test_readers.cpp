// The trainer's readers of user files, from text (the fuzz targets' entry points): the
// distiller's CSV (trainer/sindy/dataset.h). Good files read as written; every bad one is a
// UserError whose message names the file and the problem.
#include "compiler/frontend/diagnostics.h"
#include "trainer/sindy/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace {

using namespace shiftlaw;

/// The message of the UserError that parsing `text` throws ("" when it parses).
template <typename F> std::string rejection(F&& parse, const std::string& text) {
  try {
    parse(text);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

std::string csvError(const std::string& text) {
  return rejection([](const std::string& t) { sindy::parseCsv(SourceFile("d.csv", t)); }, text);
}

TEST(CsvReader, ReadsNamesAndNumbers) {
  sindy::Dataset d =
      sindy::parseCsv(SourceFile("d.csv", "episode,x,u\r\n0,1.5,-2\r\n\r\n1,+3,1e-3\r\n"));
  ASSERT_EQ(d.columns, (std::vector<std::string>{"episode", "x", "u"})); // CRLF: no '\r' kept
  ASSERT_EQ(d.values.rows(), 2);
  EXPECT_EQ(d.values(0, 1), 1.5);
  EXPECT_EQ(d.values(1, 1), 3);
  EXPECT_EQ(d.values(1, 2), 1e-3);
  EXPECT_EQ(d.column("u"), 2);
  EXPECT_EQ(d.column("v"), -1);
}

TEST(CsvReader, RejectsWithTheCellsLocation) {
  EXPECT_NE(csvError("").find("d.csv:1:1: error: empty CSV"), std::string::npos);
  EXPECT_NE(csvError("\n1\n").find("d.csv:1:1: error: the header line is empty"),
            std::string::npos);
  EXPECT_NE(csvError("x,,u\n1,2,3\n").find("d.csv:1:3: error: empty column name"),
            std::string::npos);
  EXPECT_NE(csvError("x,u\n").find("no data rows"), std::string::npos);
  EXPECT_NE(csvError("x,u\n1,2\n1,2,3\n").find("d.csv:3:5: error: 3 cells, the header has 2"),
            std::string::npos);
  EXPECT_NE(csvError("x,u\n1\n").find("d.csv:2:2: error: 1 cells, the header has 2"),
            std::string::npos);
  for (const char* cell : {"nan", "inf", "-inf", "1e999", "1 ", "0x", ""})
    EXPECT_NE(csvError(std::string("x,u\n1,") + cell + "\n").find("d.csv:2:3: error: '"),
              std::string::npos)
        << cell;
  // strtod stops at a NUL: the cell "1\0x" once read as 1.
  EXPECT_NE(csvError(std::string("x,u\n1,1\0x\n", 10)).find("is not a finite number"),
            std::string::npos);
}

// The fuzz targets' seeds are real files: each must read (else the fuzzers start from
// rejections only).
TEST(ReaderSeeds, EverySeedReads) {
  namespace fs = std::filesystem;
  fs::path corpus = fs::path(SHIFTLAW_SOURCE_DIR) / "fuzz" / "corpus";
  int seen = 0;
  for (const auto& f : fs::directory_iterator(corpus / "csv")) {
    EXPECT_NO_THROW(sindy::readCsv(f.path().string())) << f.path();
    ++seen;
  }
  EXPECT_GE(seen, 5);
}

} // namespace
