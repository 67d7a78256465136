// The semloc command line: a bad scenario exits 2 naming the file and writing nothing;
// --set is repeatable and leaves the positional arguments alone; --version.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "test_util.h"

namespace semloc {
namespace {

using testing::Replace;

TEST(SimCommand, BadScenarioExitsTwoAndWritesNothing) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "semloc_bad_input_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  {
    std::ofstream(dir / "bad.yaml") << Replace(testing::RoomScenarioYaml(), "rate: 15", "rate: -3");
  }
  const std::string cmd = std::string(SEMLOC_BINARY) + " sim " + (dir / "bad.yaml").string() + " -o " +
                          (dir / "out").string() + " 2> " + (dir / "stderr.txt").string();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
  std::ifstream err(dir / "stderr.txt");
  const std::string message((std::istreambuf_iterator<char>(err)), {});
  EXPECT_NE(message.find("error: " + (dir / "bad.yaml").string() + ":"), std::string::npos) << message;
  std::filesystem::remove_all(dir);
}

// Runs the semloc binary with `args`; its exit status, stdout into *out.
int Semloc(const std::string& args, const std::filesystem::path& dir, std::string* out) {
  const std::string cmd = std::string(SEMLOC_BINARY) + " " + args + " > " + (dir / "stdout.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::ifstream f(dir / "stdout.txt");
  out->assign((std::istreambuf_iterator<char>(f)), {});
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(Cli, SetIsRepeatableAndLeavesThePositionalsAlone) {
  const std::filesystem::path dir = testing::FreshTempDir("semloc_cli_set");
  std::ofstream(dir / "room.yaml") << testing::RoomScenarioYaml();
  std::string out;
  // --set before the scenario, twice: both apply, and the scenario is still the scenario.
  ASSERT_EQ(Semloc("sim --set seed=3 " + (dir / "room.yaml").string() + " --set duration=2 -o " +
                       (dir / "data").string() + " -q",
                   dir, &out),
            0)
      << out;
  std::ifstream truth(dir / "data" / "groundtruth.tum");  // TUM: t x y z qx qy qz qw
  ASSERT_TRUE(truth.good());
  std::string line, last;
  while (std::getline(truth, line))
    if (!line.empty()) last = line;
  const double t_last = std::stod(last.substr(0, last.find(' ')));
  EXPECT_LE(t_last, 2.0 + 1e-9) << last;  // duration=2 took effect
  EXPECT_GT(t_last, 1.5) << last;
  // A key the scenario does not have is named, from either side of the positional.
  EXPECT_EQ(Semloc("sim --set no_such_key=1 " + (dir / "room.yaml").string() + " -o " + (dir / "bad").string(), dir,
                   &out),
            2);
  EXPECT_NE(out.find("no_such_key"), std::string::npos) << out;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad"));
  std::filesystem::remove_all(dir);
}

TEST(Cli, VersionPrintsTheProjectVersion) {
  const std::filesystem::path dir = testing::FreshTempDir("semloc_cli_version");
  std::string out;
  EXPECT_EQ(Semloc("--version", dir, &out), 0);
  EXPECT_EQ(out, "semloc " SEMLOC_VERSION "\n");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace semloc
