// `semloc sim` on a bad scenario: exit status 2, the error names the file, nothing written.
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

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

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

}  // namespace
}  // namespace semloc
