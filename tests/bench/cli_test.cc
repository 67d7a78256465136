// The semloc command line: a bad scenario exits 2 naming the file and writing nothing;
// a write failure or a kill part-way leaves an existing output as it was; --set is
// repeatable and leaves the positional arguments alone; --version.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/output_files.h"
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

using semloc::testing::Semloc;

// Every file under dir, by relative path, with its content.
std::map<std::string, std::string> Snapshot(const std::filesystem::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::ifstream f(e.path(), std::ios::binary);
    files[std::filesystem::relative(e.path(), dir).string()].assign((std::istreambuf_iterator<char>(f)), {});
  }
  return files;
}

// A successful command never replaces what semloc did not write: a user's directory, an
// input of the command, or a DIR.old / DIR.partial of the user's next to the output.
TEST(Outputs, ADirectoryOfTheUsersOrAnInputIsRefusedAndItsFilesSurvive) {
  namespace fs = std::filesystem;
  const fs::path dir = testing::FreshTempDir("semloc_users_data");
  std::ofstream(dir / "room.yaml") << testing::RoomScenarioYaml();
  const std::string room = (dir / "room.yaml").string();
  std::string out;
  auto refused = [&](const std::string& args, const std::string& why) {
    SCOPED_TRACE(args);
    EXPECT_EQ(Semloc(args, dir, &out), 2) << out;
    EXPECT_NE(out.find("error: "), std::string::npos) << out;
    EXPECT_NE(out.find(why), std::string::npos) << out;
  };
  // mkdir mydata && echo precious > mydata/thesis.txt && semloc sim ... -o mydata
  fs::create_directories(dir / "mydata");
  std::ofstream(dir / "mydata" / "thesis.txt") << "precious\n";
  refused("sim " + room + " --set duration=2 -o " + (dir / "mydata").string(), "was not written by semloc");
  EXPECT_EQ(testing::Slurp(dir / "mydata" / "thesis.txt"), "precious\n");
  // A dataset semloc wrote is still an input: run --dataset D -o D, sim D/s.yaml -o D.
  const std::string data = (dir / "data").string();
  ASSERT_EQ(Semloc("sim " + room + " --set duration=2 -q -o " + data, dir, &out), 0) << out;
  fs::copy_file(dir / "room.yaml", dir / "data" / "s.yaml");
  const auto dataset = Snapshot(dir / "data");
  refused("run " + room + " --dataset " + data + " -q -o " + data, "is the input " + data);
  refused("run " + room + " --dataset " + data + " -q -o " + data + "/run", "lies inside the input");
  refused("sim " + data + "/s.yaml --set duration=2 -q -o " + data, "holds the input");
  EXPECT_EQ(Snapshot(dir / "data"), dataset);
  // A user's D.old/ and D.partial/ next to D.
  for (const char* name : {"data.old", "data.partial"}) {
    fs::create_directories(dir / name);
    std::ofstream(dir / name / "notes.txt") << "the user's";
    refused("sim " + room + " --set duration=2 -q -o " + data, std::string(name) + ": exists and was not written by semloc");
    EXPECT_EQ(testing::Slurp(dir / name / "notes.txt"), "the user's");
    fs::remove_all(dir / name);
  }
  EXPECT_EQ(Snapshot(dir / "data"), dataset);
  // A single-file output: a device node (a FIFO stands in for /dev/null) or a symlink is
  // refused, and a symlink planted at the name a fixed-suffix writer used is not followed.
  const std::string run = (dir / "run").string();
  ASSERT_EQ(Semloc("run " + room + " --set localization.filter.particles=300 -q -o " + run, dir, &out), 0) << out;
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  refused("report " + run + " -o " + (dir / "fifo").string(), "is not a regular file");
  EXPECT_TRUE(fs::is_fifo(fs::symlink_status(dir / "fifo")));
  std::ofstream(dir / "victim.txt") << "the user's";
  fs::create_symlink(dir / "victim.txt", dir / "link.html");
  refused("report " + run + " -o " + (dir / "link.html").string(), "is a symbolic link");
  fs::create_symlink(dir / "victim.txt", dir / "r.html.tmp");
  ASSERT_EQ(Semloc("report " + run + " -o " + (dir / "r.html").string(), dir, &out), 0) << out;
  EXPECT_EQ(testing::Slurp(dir / "victim.txt"), "the user's");
  EXPECT_TRUE(fs::is_regular_file(fs::symlink_status(dir / "r.html")));
  fs::remove_all(dir);
}

TEST(Outputs, AWriteFailureOrAKillPartWayLeavesTheExistingOutputAsItWas) {
  // A file-size limit (ulimit -f, 512-byte blocks) makes a write fail part-way: semloc
  // ignores SIGXFSZ, so the write returns EFBIG (an error, exit 2). A run killed part-way
  // (SIGKILL) leaves its staging behind. Either way the previous output stays as it was.
  namespace fs = std::filesystem;
  const fs::path dir = testing::FreshTempDir("semloc_atomic_outputs");
  std::ofstream(dir / "room.yaml") << testing::RoomScenarioYaml();
  const std::string room = (dir / "room.yaml").string();
  std::string out;
  ASSERT_EQ(Semloc("sim " + room + " -o " + (dir / "data").string(), dir, &out), 0) << out;
  const std::string run = "run " + room + " --set localization.filter.particles=300 -q -o " + (dir / "run").string();
  ASSERT_EQ(Semloc(run, dir, &out), 0) << out;
  const std::string carmen_log = std::string(SEMLOC_SOURCE_DIR) + "/data/laser/orebro-corrected.log.gz";
  const std::string import = "import carmen " + carmen_log + " -q -o " + (dir / "imported").string();
  ASSERT_EQ(Semloc(import, dir, &out), 0) << out;
  fs::create_directories(dir / "map");
  const std::string map = "map build " + (dir / "data").string() + " -q -o " + (dir / "map" / "room.yaml").string();
  ASSERT_EQ(Semloc(map, dir, &out), 0) << out;
  // A sweep's finished cells stay, and a cell cut short appears not at all.
  std::ofstream(dir / "sweep.yaml") << "name: two\nscenarios: [room.yaml]\nseeds: [1, 2]\n"
                                       "set: {localization.filter.particles: 300}\n";
  const std::string sweep = "sweep " + (dir / "sweep.yaml").string() + " -j 1 -q -o " + (dir / "sweep").string();
  ASSERT_EQ(Semloc(sweep, dir, &out), 0) << out;
  fs::remove_all(dir / "sweep" / "cells" / "0001");
  std::ofstream(dir / "data" / "mine.txt") << "a file of the user's";
  const auto data = Snapshot(dir / "data"), runs = Snapshot(dir / "run"), imported = Snapshot(dir / "imported"),
             maps = Snapshot(dir / "map"), cells = Snapshot(dir / "sweep" / "cells");
  const std::vector<std::pair<std::string, fs::path>> commands = {
      {"sim " + room + " --set seed=8 -o " + (dir / "data").string(), dir / "data.partial"},
      // sensors.bin is written as the frames come, by the packing thread: its failure too.
      {"sim " + room + " --set seed=8 --format binary -o " + (dir / "data").string(), dir / "data.partial"},
      {run + " --set seed=8", dir / "run.partial"},
      {import + " --range-max 20", dir / "imported.partial"},
      {import + " --format binary", dir / "imported.partial"},
      {map + " --resolution 0.02", dir / "map" / ".room.tmp-*"},  // no temporary: the snapshot below
      {sweep, dir / "sweep" / "cells" / ".0001.partial"}};
  for (const auto& [cmd, staging] : commands) {
    for (const bool killed : {false, true}) {
      // semloc ignores SIGXFSZ (a write over ulimit -f is an error it reports); a kill
      // part-way is SIGKILL a second into a run made long enough to be still going then.
      const bool long_run = cmd.rfind("sim ", 0) == 0 || cmd.rfind("run ", 0) == 0;
      if (killed && !long_run) continue;
      SCOPED_TRACE(cmd + (killed ? " (killed)" : " (EFBIG)"));
      const std::string shell = killed ? "exec timeout -s KILL 1 " + std::string(SEMLOC_BINARY) + " " + cmd +
                                             " --set duration=3000"
                                       : "ulimit -f 16; exec " + std::string(SEMLOC_BINARY) + " " + cmd;
      const int status = std::system(("sh -c \"" + shell + "\" > " + (dir / "log.txt").string() + " 2>&1").c_str());
      if (killed) {  // timeout reports a KILLed command as 128 + 9
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 128 + SIGKILL) << status;
      } else {
        ASSERT_TRUE(WIFEXITED(status));
        EXPECT_EQ(WEXITSTATUS(status), 2);
        std::ifstream log(dir / "log.txt");
        const std::string text((std::istreambuf_iterator<char>(log)), {});
        EXPECT_NE(text.find("write failed: File too large"), std::string::npos) << text;
        EXPECT_FALSE(fs::exists(staging));
      }
      EXPECT_EQ(Snapshot(dir / "data"), data);
      EXPECT_EQ(Snapshot(dir / "run"), runs);
      EXPECT_EQ(Snapshot(dir / "imported"), imported);
      // A killed map build may leave its temporary files; the map pair is as it was.
      auto map_now = Snapshot(dir / "map");
      std::erase_if(map_now, [&](const auto& file) { return killed && file.first.starts_with(".room.tmp-"); });
      EXPECT_EQ(map_now, maps);
      // A killed sweep may leave the cell's staging (.0001.partial/ and the run's own
      // .0001.partial.partial/); the finished cell is as it was and 0001 is absent.
      auto cells_now = Snapshot(dir / "sweep" / "cells");
      std::erase_if(cells_now, [](const auto& file) { return file.first.starts_with(".0001.partial"); });
      EXPECT_EQ(cells_now, cells);
      EXPECT_FALSE(fs::exists(dir / "sweep" / "cells" / "0001"));
    }
  }
  // The next run that succeeds clears the killed run's staging and replaces the output
  // whole: the user's file went with the old dataset.
  ASSERT_EQ(Semloc("sim " + room + " --set seed=8 -o " + (dir / "data").string(), dir, &out), 0) << out;
  EXPECT_FALSE(fs::exists(dir / "data.partial"));
  EXPECT_FALSE(fs::exists(dir / "data" / "mine.txt"));
  EXPECT_NE(Snapshot(dir / "data"), data);
  fs::remove_all(dir);
}

TEST(Cli, InputCausedFailuresExitTwoNamingTheInput) {
  // Each of these was an "internal error" (exit 1, no file named) before.
  namespace fs = std::filesystem;
  const fs::path dir = testing::FreshTempDir("semloc_cli_exit_two");
  std::ofstream(dir / "a_file") << "x";
  std::ofstream(dir / "room.yaml") << testing::RoomScenarioYaml();
  std::ofstream(dir / "bad.json") << R"({"benchmarks": [{"name": 3}]})";
  std::ofstream(dir / "ok.json") << R"({"benchmarks": []})";
  fs::create_directories(dir / "map_dir.yaml");
  std::ofstream(dir / "map_world.yaml") << "name: x\nduration: 5\nworld: {map: " << (dir / "map_dir.yaml").string()
                                        << "}\ntrajectory: {waypoints: [[0, 0], [1, 0]]}\nsensors: {laser: {}}\n";
  const std::string sweep = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/sweeps/seed1_table1.yaml";
  const std::string corridor = std::string(SEMLOC_SOURCE_DIR) + "/scenarios/corridor_symmetric.yaml";
  const std::string too_long = (dir / std::string(300, 'n')).string();
  {
    std::ofstream bomb(dir / "bomb.yaml");
    bomb << "name: bomb\na0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
    for (int k = 1; k <= 9; ++k) {
      bomb << "a" << k << ": &a" << k << " [";
      for (int i = 0; i < 10; ++i) bomb << (i ? ", *a" : "*a") << k - 1;
      bomb << "]\n";
    }
  }
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"sweep " + sweep + " -q -o " + (dir / "a_file").string(), "error: " + (dir / "a_file").string() + ": "},
      {"bench-plot " + (dir / "bad.json").string() + " -o " + (dir / "plots").string(),
       "error: " + (dir / "bad.json").string() + ": not Google Benchmark JSON"},
      {"bench-plot " + (dir / "ok.json").string() + " -o " + (dir / "a_file").string(),
       "error: " + (dir / "a_file").string() + ": exists and is not a directory"},
      {"sim " + (dir / "map_world.yaml").string() + " -o " + (dir / "out").string(),
       "is a directory, expected a map_server YAML file"},
      {"reloc train " + corridor + " -o " + (dir / "m.pt").string() + " --size 0", "error: <command line>: --size: "},
      {"reloc train " + corridor + " -o " + (dir / "m.pt").string() + " --m-per-px nan", "error: <command line>: --m-per-px: "},
      {"sim " + (dir / "room.yaml").string() + " -o " + (dir / "a_file").string(),
       "error: " + (dir / "a_file").string() + ": exists and is not a directory"},
      // A name longer than the system's NAME_MAX: std::filesystem's throwing lookups
      // aborted on it (found by tests/fuzz/sweep).
      {"run " + too_long + ".yaml -o " + (dir / "out").string(), "error: " + too_long + ".yaml: cannot open file"},
      {"run " + (dir / "room.yaml").string() + " --dataset " + too_long + " -o " + (dir / "out").string(),
       "error: " + too_long + ": not a dataset directory"},
      {"report " + too_long + " -o " + (dir / "r.html").string(), "error: " + too_long + ": expected a run directory"},
      // CLI11's parse errors in semloc's one form, with where the usage is.
      {"run -o " + (dir / "out").string(), "error: <command line>: scenario is required\nRun 'semloc --help'"},
      {"sim " + (dir / "room.yaml").string() + " -o " + (dir / "out").string() + " --nonsense",
       "error: <command line>: The following argument was not expected: --nonsense"},
      {"import carmen " + std::string(SEMLOC_SOURCE_DIR) + "/data/laser/orebro-corrected.log.gz -q --seed -1 -o " +
           (dir / "out").string(),
       "error: <command line>: --seed"},
      {"sim " + (dir / "room.yaml").string() + " --set duration.=1 -o " + (dir / "out").string(),
       "'duration.=1': empty key in path"},
      // A YAML alias bomb: refused before it is walked (sim/world/yaml_section.h).
      {"sim " + (dir / "bomb.yaml").string() + " -o " + (dir / "out").string(), "aliases nested in aliases?"},
  };
  for (const auto& [args, expected] : cases) {
    std::string out;
    EXPECT_EQ(Semloc(args, dir, &out), 2) << args << "\n" << out;
    EXPECT_NE(out.find(expected), std::string::npos) << args << "\n" << out;
    EXPECT_EQ(out.find("internal error"), std::string::npos) << args << "\n" << out;
  }
  // An output replaces its directory whole, so `-o .` (run from the temp dir, which it
  // would otherwise replace) is refused before anything is written: as the directory
  // that holds the input, and with the input elsewhere as the current directory.
  fs::create_directories(dir / "work");
  for (const auto& [scenario, why] : {std::pair<std::string, std::string>{"room.yaml", "holds the input room.yaml"},
                                      {"../room.yaml", "is the current directory or holds it"}}) {
    const fs::path cwd = scenario == "room.yaml" ? dir : dir / "work";
    const int status = std::system(
        ("cd " + cwd.string() + " && " + SEMLOC_BINARY + " sim " + scenario + " -o . > " + (dir / "log.txt").string() + " 2>&1").c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2);
    const std::string text = testing::Slurp(dir / "log.txt");
    EXPECT_NE(text.find("error: .: " + why), std::string::npos) << text;
    EXPECT_TRUE(fs::exists(dir / "room.yaml"));
  }
  fs::remove_all(dir);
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

namespace semloc {
namespace {

// A replay needs only the files its method reads; a recording without ground truth runs
// and is not scored; scenario keys the replay does not read are named in a warning.
TEST(Replay, AMethodReadsOnlyItsFilesAndARecordingWithoutTruthRuns) {
  namespace fs = std::filesystem;
  const fs::path dir = testing::FreshTempDir("semloc_replay_files");
  std::ofstream(dir / "room.yaml") << testing::RoomScenarioYaml();
  const std::string room = (dir / "room.yaml").string(), data = (dir / "data").string();
  std::string out;
  ASSERT_EQ(testing::Semloc("sim " + room + " -q -o " + data, dir, &out), 0) << out;
  const std::string raw = "run " + room + " --dataset " + data + " --set localization.feature_points=false " +
                          "--set localization.filter.particles=300 -q -o ";
  ASSERT_EQ(testing::Semloc(raw + (dir / "all").string(), dir, &out), 0) << out;
  // Raw boxes read neither the feature points nor the laser; a recording may lack events.
  for (const char* f : {"features.csv", "laser.csv", "events.csv"}) fs::remove(dir / "data" / f);
  ASSERT_EQ(testing::Semloc(raw + (dir / "some").string(), dir, &out), 0) << out;
  EXPECT_EQ(testing::Slurp(dir / "some" / "estimate.tum"), testing::Slurp(dir / "all" / "estimate.tum"));
  // A method that reads them still needs them, and says which file is missing.
  EXPECT_EQ(testing::Semloc("run " + room + " --dataset " + data + " -q -o " + (dir / "tracked").string(), dir, &out), 2);
  EXPECT_NE(out.find("features.csv"), std::string::npos) << out;
  // --set keys of the sensors, trajectory and duration do nothing in a replay: named.
  ASSERT_EQ(testing::Semloc(raw + (dir / "keys").string() + " --set duration=3 --set sensors.camera.center_white_px=100",
                            dir, &out), 0) << out;
  EXPECT_NE(out.find("these --set keys do nothing: duration, sensors.camera.center_white_px"), std::string::npos) << out;
  EXPECT_EQ(testing::Slurp(dir / "keys" / "estimate.tum"), testing::Slurp(dir / "all" / "estimate.tum"));
  // Without ground truth: the estimates, nothing scored.
  fs::remove(dir / "data" / "groundtruth.tum");
  ASSERT_EQ(testing::Semloc("run " + room + " --dataset " + data + " --set localization.feature_points=false " +
                                "--set localization.filter.particles=300 -o " + (dir / "blind").string(), dir, &out), 0)
      << out;
  EXPECT_NE(out.find("no ground truth: the estimates are written"), std::string::npos) << out;
  const std::string metrics = testing::Slurp(dir / "blind" / "metrics.json");
  EXPECT_NE(metrics.find("\"ground_truth\": false"), std::string::npos) << metrics;
  EXPECT_NE(metrics.find("\"convergence_time_s\": null"), std::string::npos) << metrics;
  EXPECT_FALSE(fs::exists(dir / "blind" / "errors.csv"));
  // The same estimates as with the truth, at the height 0 (the truth's z is the camera's).
  const std::string blind = testing::Slurp(dir / "blind" / "estimate.tum"), seen = testing::Slurp(dir / "all" / "estimate.tum");
  EXPECT_EQ(std::count(blind.begin(), blind.end(), '\n'), std::count(seen.begin(), seen.end(), '\n'));
  EXPECT_EQ(blind.substr(0, blind.find(' ', blind.find(' ') + 1)), seen.substr(0, seen.find(' ', seen.find(' ') + 1)));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace semloc

namespace semloc {
namespace {

// Runs `semloc ARGS` in the background, waits (at most 10 s) for `ready` to exist, then
// `delay` more, then sends SIGINT; the exit status, and the output in *log.
int InterruptWhen(const std::string& args, const std::filesystem::path& ready, const std::string& delay,
                  const std::filesystem::path& dir, std::string* log) {
  std::ofstream(dir / "int.sh") << SEMLOC_BINARY << " " << args << " > '" << (dir / "int.log").string()
                                 << "' 2>&1 &\npid=$!\nn=0\nwhile [ ! -e '" << ready.string()
                                 << "' ] && [ $n -lt 200 ]; do sleep 0.05; n=$((n+1)); done\nsleep " << delay
                                 << "\nkill -INT $pid\nwait $pid\n";
  const int status = std::system(("bash '" + (dir / "int.sh").string() + "'").c_str());
  *log = testing::Slurp(dir / "int.log");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// SIGINT part-way: `interrupted`, exit 130, the staging directory removed and nothing
// else written; a sweep keeps its finished cells and resumes from them.
TEST(Outputs, SigintStopsCleanlyAndASweepResumes) {
  namespace fs = std::filesystem;
  const fs::path dir = testing::FreshTempDir("semloc_sigint");
  std::ofstream(dir / "room.yaml") << testing::RoomScenarioYaml();
  const std::string room = (dir / "room.yaml").string();
  std::string log;
  // sim: once its staging directory is there; run (which stages its files at the end):
  // a second in, with the scenario (the room's file) as the thing that exists.
  for (const auto& [cmd, ready] :
       {std::pair<std::string, fs::path>{"sim " + room + " --set duration=3000 -q -o " + (dir / "data").string(),
                                         dir / "data.partial" / kOutputMarker},
        {"run " + room + " --set duration=3000 --set localization.filter.particles=300 -q -o " + (dir / "data").string(),
         dir / "room.yaml"}}) {
    SCOPED_TRACE(cmd);
    EXPECT_EQ(InterruptWhen(cmd, ready, "1", dir, &log), 130) << log;
    EXPECT_NE(log.find("interrupted"), std::string::npos) << log;
    EXPECT_FALSE(fs::exists(dir / "data.partial"));
    EXPECT_FALSE(fs::exists(dir / "data"));
  }
  // A sweep of cells of about a second each, interrupted as its first cell is done.
  std::ofstream(dir / "sweep.yaml") << "name: eight\nscenarios: [room.yaml]\nseeds: 8\n"
                                       "set: {duration: 200, localization.filter.particles: 300}\n";
  const std::string sweep = "sweep " + (dir / "sweep.yaml").string() + " -j 1 -q -o " + (dir / "sweep").string();
  EXPECT_EQ(InterruptWhen(sweep, dir / "sweep" / "cells" / "0000", "0.1", dir, &log), 130) << log;
  EXPECT_NE(log.find("interrupted"), std::string::npos) << log;
  int done = 0;
  for (const auto& e : fs::directory_iterator(dir / "sweep" / "cells")) {
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
    ++done;
  }
  EXPECT_GE(done, 1);
  EXPECT_LT(done, 8);
  ASSERT_EQ(testing::Semloc(sweep, dir, &log), 0) << log;  // resumes: the rest of the cells
  EXPECT_TRUE(fs::exists(dir / "sweep" / "cells" / "0007" / "metrics.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace semloc
