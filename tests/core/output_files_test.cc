// Outputs that never lose a user's data: a directory is replaced only when semloc wrote
// it, a file only when it is a regular file, a temporary is never one a symlink points
// at, a write failure leaves the target as it was, and an output over an input is refused.
#include "core/output_files.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "test_util.h"

namespace semloc {
namespace {
namespace fs = std::filesystem;
using testing::Slurp;

// The names in dir, sorted.
std::vector<std::string> Names(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}


TEST(StagedDirectory, RefusesADirectorySemlocDidNotWriteAndItsFilesSurvive) {
  const fs::path root = testing::FreshTempDir("semloc_staged_user_dir");
  fs::create_directories(root / "mydata");
  std::ofstream(root / "mydata" / "thesis.txt") << "precious";
  const std::string message = testing::InputErrorOf([&] { StagedDirectory out((root / "mydata").string()); });
  EXPECT_NE(message.find("was not written by semloc"), std::string::npos) << message;
  EXPECT_EQ(Slurp(root / "mydata" / "thesis.txt"), "precious");
  EXPECT_EQ(Names(root), std::vector<std::string>{"mydata"});  // no staging left either
  fs::remove_all(root);
}

TEST(StagedDirectory, ReplacesAnEmptyDirectoryOrOneItWroteAndMarksWhatItWrites) {
  const fs::path root = testing::FreshTempDir("semloc_staged_replace");
  fs::create_directories(root / "empty");
  for (int round = 0; round < 2; ++round) {  // the second round replaces the first's output
    StagedDirectory out((root / "empty").string());
    std::ofstream(fs::path(out.path()) / "result.txt") << "round " << round;
    out.Commit();
    EXPECT_TRUE(IsSemlocOutput((root / "empty").string()));
    EXPECT_EQ(Slurp(root / "empty" / "result.txt"), "round " + std::to_string(round));
  }
  EXPECT_EQ(Names(root), std::vector<std::string>{"empty"});  // DIR.old removed after the commit
  EXPECT_NE(Slurp(root / "empty" / kOutputMarker).find("\"written_by\": \"semloc\""), std::string::npos);
  fs::remove_all(root);
}

TEST(StagedDirectory, RemovesOnlyStagingNamesThatCarryTheMarker) {
  const fs::path root = testing::FreshTempDir("semloc_staged_names");
  for (const char* name : {"out.partial", "out.old"}) {
    SCOPED_TRACE(name);
    fs::create_directories(root / name);
    std::ofstream(root / name / "notes.txt") << "the user's";
    const std::string message = testing::InputErrorOf([&] { StagedDirectory out((root / "out").string()); });
    EXPECT_NE(message.find(std::string(name) + ": exists and was not written by semloc"), std::string::npos) << message;
    EXPECT_EQ(Slurp(root / name / "notes.txt"), "the user's");
    fs::remove_all(root / name);
  }
  // A killed run's staging (it carries the marker) is cleared by the next run.
  fs::create_directories(root / "out.partial");
  std::ofstream(root / "out.partial" / kOutputMarker) << "{}\n";
  std::ofstream(root / "out.partial" / "half") << "x";
  StagedDirectory next((root / "out").string());
  EXPECT_FALSE(fs::exists(root / "out.partial" / "half"));
  next.Commit();
  EXPECT_EQ(Names(root), std::vector<std::string>{"out"});
  fs::remove_all(root);
}

TEST(StagedDirectory, WithoutCommitLeavesTheTargetAsItWas) {
  const fs::path root = testing::FreshTempDir("semloc_staged_abort");
  {
    StagedDirectory first((root / "out").string());
    std::ofstream(fs::path(first.path()) / "a") << "1";
    first.Commit();
  }
  {
    StagedDirectory second((root / "out").string());  // an error part-way: no Commit()
    std::ofstream(fs::path(second.path()) / "a") << "2";
  }
  EXPECT_EQ(Slurp(root / "out" / "a"), "1");
  EXPECT_EQ(Names(root), std::vector<std::string>{"out"});
  fs::remove_all(root);
}

TEST(StagedFile, RefusesToReplaceWhatIsNotARegularFile) {
  const fs::path root = testing::FreshTempDir("semloc_staged_file_kinds");
  ASSERT_EQ(::mkfifo((root / "fifo").c_str(), 0600), 0);  // stands in for a device node such as /dev/null
  fs::create_directories(root / "dir");
  std::ofstream(root / "real.txt") << "kept";
  fs::create_symlink(root / "real.txt", root / "link.txt");
  EXPECT_NE(testing::InputErrorOf([&] { WriteFileAtomically((root / "fifo").string(), "x"); }).find("is not a regular file"),
            std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { WriteFileAtomically((root / "dir").string(), "x"); }).find("is not a regular file"),
            std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { WriteFileAtomically((root / "link.txt").string(), "x"); }).find("symbolic link"),
            std::string::npos);
  EXPECT_EQ(Slurp(root / "real.txt"), "kept");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(root / "fifo")));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(root / "link.txt")));
  EXPECT_EQ(Names(root), (std::vector<std::string>{"dir", "fifo", "link.txt", "real.txt"}));  // no temporary left
  fs::remove_all(root);
}

TEST(StagedFile, NeverWritesThroughAPlantedSymlink) {
  const fs::path root = testing::FreshTempDir("semloc_staged_file_symlink");
  std::ofstream(root / "victim.txt") << "the user's";
  // The names a fixed-suffix writer would have used.
  fs::create_symlink(root / "victim.txt", root / "x.yaml.tmp");
  fs::create_symlink(root / "victim.txt", root / "x.yaml.partial");
  WriteFileAtomically((root / "x.yaml").string(), "written");
  EXPECT_EQ(Slurp(root / "x.yaml"), "written");
  EXPECT_EQ(Slurp(root / "victim.txt"), "the user's");
  struct stat st;
  ASSERT_EQ(::stat((root / "x.yaml").c_str(), &st), 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  EXPECT_EQ(st.st_mode & 0777, 0666 & ~mask);  // mkstemp's 0600 is not what the user gets
  fs::remove_all(root);
}

TEST(StagedFile, AFailedWriteLeavesTheTargetAsItWasAndNoTemporary) {
  const fs::path root = testing::FreshTempDir("semloc_staged_file_efbig");
  std::ofstream(root / "a.txt") << "old a";
  std::ofstream(root / "b.txt") << "old b";
  // A file-size limit makes the second file's write fail with EFBIG (SIGXFSZ ignored, as
  // semloc's main does); the first file, written whole, is not renamed either.
  struct rlimit before;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &before), 0);
  struct rlimit limit = before;
  limit.rlim_cur = 4096;
  auto* previous = std::signal(SIGXFSZ, SIG_IGN);
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &limit), 0);
  const std::string big(10000, 'x');
  const std::string message = testing::InputErrorOf([&] {
    WriteFilesAtomically({{(root / "a.txt").string(), "new a"}, {(root / "b.txt").string(), big}});
  });
  ::setrlimit(RLIMIT_FSIZE, &before);
  std::signal(SIGXFSZ, previous);
  EXPECT_NE(message.find((root / "b.txt").string() + ": write failed: File too large"), std::string::npos) << message;
  EXPECT_EQ(Slurp(root / "a.txt"), "old a");
  EXPECT_EQ(Slurp(root / "b.txt"), "old b");
  EXPECT_EQ(Names(root), (std::vector<std::string>{"a.txt", "b.txt"}));
  fs::remove_all(root);
}

TEST(PrepareOutputDirectory, TakesANewEmptyOrMarkedDirectoryOnly) {
  const fs::path root = testing::FreshTempDir("semloc_prepare_output");
  PrepareOutputDirectory((root / "new").string());
  EXPECT_TRUE(IsSemlocOutput((root / "new").string()));
  std::ofstream(root / "new" / "cell") << "kept";
  PrepareOutputDirectory((root / "new").string());  // a second time: written into in place
  EXPECT_EQ(Slurp(root / "new" / "cell"), "kept");
  fs::create_directories(root / "user");
  std::ofstream(root / "user" / "thesis.txt") << "precious";
  EXPECT_NE(testing::InputErrorOf([&] { PrepareOutputDirectory((root / "user").string()); }).find("was not written by semloc"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(root / "user" / kOutputMarker));
  fs::remove_all(root);
}

TEST(RefuseOutputOverInputs, RefusesAnOutputThatIsHoldsOrLiesInsideAnInput) {
  const fs::path root = testing::FreshTempDir("semloc_output_over_input");
  fs::create_directories(root / "data");
  std::ofstream(root / "data" / "s.yaml") << "name: s\n";
  const std::string data = (root / "data").string(), scenario = (root / "data" / "s.yaml").string();
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs(data, {data}); }).find("is the input"), std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs(data + "/", {data}); }).find("is the input"), std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs(data, {scenario}); }).find("holds the input"), std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs(root.string(), {scenario}); }).find("holds the input"),
            std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs(data + "/run", {data}); }).find("lies inside the input"),
            std::string::npos);
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs(data + "/../data/./", {scenario}); }).find("holds the input"),
            std::string::npos);
  // Through a symlink, and through the staging names semloc would use for the output.
  fs::create_symlink(root / "data", root / "alias");
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs((root / "alias").string(), {data}); }).find("is the input"),
            std::string::npos);
  fs::create_directories(root / "out.partial");
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs((root / "out").string(), {(root / "out.partial").string()}); }),
            "");
  EXPECT_EQ(testing::InputErrorOf([&] { RefuseOutputOverInputs(data + "/report.html", {data}, /*may_lie_inside=*/true); }), "");
  EXPECT_NE(testing::InputErrorOf([&] { RefuseOutputOverInputs(data, {data}, /*may_lie_inside=*/true); }), "");
  // Siblings that only share a prefix of their names are apart.
  EXPECT_EQ(testing::InputErrorOf([&] { RefuseOutputOverInputs((root / "data2").string(), {data}); }), "");
  EXPECT_EQ(testing::InputErrorOf([&] { RefuseOutputOverInputs((root / "run").string(), {data, scenario, ""}); }), "");
  fs::remove_all(root);
}

}  // namespace
}  // namespace semloc
