#include "bench/harness/progress.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace semloc::harness {
namespace {

std::string Report(Progress::Mode mode, long total, long steps, double delay_s) {
  std::FILE* f = std::tmpfile();
  {
    Progress p("semloc test", total, "frames", false, mode, f, delay_s);
    for (long i = 0; i < steps; ++i) p.Advance();
  }
  std::rewind(f);
  std::string out;
  for (int c; (c = std::fgetc(f)) != EOF;) out += static_cast<char>(c);
  std::fclose(f);
  return out;
}

TEST(Progress, ALogGetsALineEveryTenPercentAndNoCarriageReturn) {
  const std::string out = Report(Progress::Mode::kLines, 200, 200, 0);
  EXPECT_EQ(out.find('\r'), std::string::npos) << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 10) << out;
  EXPECT_NE(out.find("semloc test: 20/200 frames ( 10 %), "), std::string::npos) << out;
  EXPECT_NE(out.find("frames/s"), std::string::npos) << out;
  EXPECT_NE(out.find(" left"), std::string::npos) << out;
  EXPECT_NE(out.find("semloc test: 200/200 frames (100 %)"), std::string::npos) << out;
}

TEST(Progress, AnUnfinishedLogSaysWhereItStopped) {
  const std::string out = Report(Progress::Mode::kLines, 200, 50, 0);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 3) << out;  // 10 %, 20 %, and the end at 25 %
  EXPECT_NE(out.find("50/200 frames ( 25 %), 0 s"), std::string::npos) << out;
}

TEST(Progress, ATerminalLineIsRedrawnInPlaceAndEnded) {
  const std::string out = Report(Progress::Mode::kTerminal, 100, 100, 0);
  EXPECT_NE(out.find('\r'), std::string::npos);
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << out;
  EXPECT_EQ(out.back(), '\n');
}

TEST(Progress, AShortCommandOrAQuietOnePrintsNothing) {
  EXPECT_EQ(Report(Progress::Mode::kLines, 100, 100, 60), "");
  EXPECT_EQ(Report(Progress::Mode::kOff, 100, 100, 0), "");
}

}  // namespace
}  // namespace semloc::harness
