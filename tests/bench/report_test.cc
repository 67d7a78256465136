#include "bench/harness/report.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "test_util.h"

namespace semloc {
namespace {

namespace fs = std::filesystem;
using semloc::testing::Semloc;
using semloc::testing::Slurp;

TEST(Markdown, TablesParagraphsListsAndEscaping) {
  const std::string html = harness::MarkdownToHtml(
      "Sweep t: 2 of 2 cells, **bold** and `code`.\nsecond line\n\n| a | b<c |\n|---|---|\n| 1 | x |\n| 2 | y |\n\n"
      "- one\n- two\n");
  EXPECT_NE(html.find("<p>Sweep t: 2 of 2 cells, <b>bold</b> and <code>code</code>. second line</p>"), std::string::npos)
      << html;
  EXPECT_NE(html.find("<div class=\"scroll\"><table class=\"sortable\"><thead><tr><th title=\"click to sort\">a</th>"
                      "<th title=\"click to sort\">b&lt;c</th></tr></thead>"),
            std::string::npos)
      << html;
  EXPECT_NE(html.find("<tr><td>1</td><td>x</td></tr>\n<tr><td>2</td><td>y</td></tr>"), std::string::npos) << html;
  EXPECT_EQ(html.find("---"), std::string::npos) << html;
  EXPECT_NE(html.find("<ul>\n<li>one</li>\n<li>two</li>\n</ul>"), std::string::npos) << html;
}

class ReportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = semloc::testing::FreshTempDir("semloc_report_test");
    std::ofstream(dir_ / "room.yaml") << semloc::testing::RoomScenarioYaml();
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The page opened as page#selftest in headless chromium: its self-test line, and the
  // console messages chromium logged (none expected).
  std::string OpenInChromium(const fs::path& page, std::string* console) {
    const fs::path err = dir_ / "chromium.err", dom = dir_ / "chromium.dom";
    const std::string cmd = "timeout 120 chromium --headless --no-sandbox --disable-gpu --no-first-run --user-data-dir=" +
                            (dir_ / "profile").string() + " --enable-logging=stderr --v=0 --dump-dom 'file://" +
                            fs::absolute(page).string() + "#selftest' > " + dom.string() + " 2> " + err.string();
    const int status = std::system(cmd.c_str());
    EXPECT_EQ(status, 0) << cmd << "\n" << Slurp(err);
    console->clear();
    std::ifstream lines(err);
    for (std::string line; std::getline(lines, line);)
      if (line.find(":CONSOLE") != std::string::npos) *console += line + "\n";
    std::smatch m;
    const std::string text = Slurp(dom);
    return std::regex_search(text, m, std::regex("<pre id=\"selftest\">([^<]*)</pre>")) ? m[1].str() : "";
  }

  // "images N/N decoded; tables K/K sorted; errors 0; load T ms" with K >= min_tables
  // and T < 2000.
  void ExpectSelfTestPasses(const std::string& line, int min_images, int min_tables) {
    std::smatch m;
    ASSERT_TRUE(std::regex_match(line, m, std::regex(R"(images (\d+)/(\d+) decoded; tables (\d+)/(\d+) sorted; errors (\d+); load (\d+) ms)")))
        << "no self-test result: '" << line << "'";
    EXPECT_EQ(m[1], m[2]) << "an image did not decode";
    EXPECT_GE(std::stoi(m[2]), min_images);
    EXPECT_EQ(m[3], m[4]) << "a table did not sort";
    EXPECT_GE(std::stoi(m[4]), min_tables);
    EXPECT_EQ(m[5], "0") << "script errors";
    EXPECT_LT(std::stoi(m[6]), 2000) << "the page took " << m[6] << " ms to load";
  }

  fs::path dir_;
};

TEST_F(ReportTest, ARunsReportHoldsItsFiguresTimingsPlotsVideoAndScenario) {
  std::string out;
  ASSERT_EQ(Semloc("run " + (dir_ / "room.yaml").string() + " -o " + (dir_ / "run").string() +
                       " -q --video --set localization.filter.particles=1500"
                       " --set 'faults=[{type: camera_blackout, t: 2, duration: 1}]'",
                   dir_, &out), 0) << out;
  ASSERT_EQ(Semloc("report " + (dir_ / "run").string() + " -o " + (dir_ / "run" / "report.html").string(), dir_, &out), 0)
      << out;
  const std::string html = Slurp(dir_ / "run" / "report.html");
  for (const char* part : {"<h2>Per-stage timing (ms per call)</h2>", "<td>mcl_update</td>", "data:image/png;base64,",
                           "<video controls preload=\"metadata\" src=\"video.mp4\">", "particles: 1500",
                           "<h2>Faults</h2>", "<td>camera_blackout</td><td>2.0</td><td>1.0</td>",
                           "semloc run: room"})
    EXPECT_NE(html.find(part), std::string::npos) << part;
  EXPECT_EQ(html.find("http"), std::string::npos) << "a self-contained page needs no network";
  std::string console;
  ExpectSelfTestPasses(OpenInChromium(dir_ / "run" / "report.html", &console), 2, 1);  // timings (one fault: no sort)
  EXPECT_EQ(console, "");
}

TEST_F(ReportTest, TheSeedOneSweepsReportOpensInChromiumWithoutErrors) {
  std::string out;
  const std::string sweep = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/sweeps/seed1_table1.yaml";
  ASSERT_EQ(Semloc("sweep " + sweep + " -o " + (dir_ / "sweep").string() + " -q", dir_, &out), 0) << out;
  ASSERT_EQ(Semloc("report " + (dir_ / "sweep").string() + " -o " + (dir_ / "sweep.html").string(), dir_, &out), 0) << out;
  const std::string html = Slurp(dir_ / "sweep.html");
  for (const char* part : {"<h2>Configurations</h2>", "<h2>Paired comparisons</h2>", "<h2>Cells</h2>", "1 vs 0",
                           "seed1_table1"})
    EXPECT_NE(html.find(part), std::string::npos) << part;
  std::string console;
  ExpectSelfTestPasses(OpenInChromium(dir_ / "sweep.html", &console), 0, 2);  // configurations, cells
  EXPECT_EQ(console, "");
}

TEST_F(ReportTest, ATableACommandWroteAndBadInput) {
  std::ofstream(dir_ / "t.md") << "Table I analog: room\n\n| Error | Without | With |\n|---|---|---|\n| Mean (m) | 0.2 | 0.1 |\n";
  std::string out;
  ASSERT_EQ(Semloc("report " + (dir_ / "t.md").string() + " -o " + (dir_ / "t.html").string(), dir_, &out), 0) << out;
  EXPECT_NE(Slurp(dir_ / "t.html").find("<td>Mean (m)</td><td>0.2</td>"), std::string::npos);
  fs::create_directories(dir_ / "empty");
  EXPECT_EQ(Semloc("report " + (dir_ / "empty").string() + " -o " + (dir_ / "e.html").string(), dir_, &out), 2);
  EXPECT_NE(out.find("expected a run directory (metrics.json), a sweep directory (sweep.json)"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(dir_ / "e.html"));
}

}  // namespace
}  // namespace semloc
