// Shared fixtures: a small, fully specified scenario text to edit per test.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/error.h"

namespace semloc::testing {

// `text` with the first `from` replaced by `to`; a test failure when `from` is absent
// (the fixture changed under the test).
inline std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

// An empty directory of its own under the system temp dir: named with the process id,
// since ctest runs tests in parallel processes.
inline std::filesystem::path FreshTempDir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// The message of the InputError f() throws; "" when it throws none.
template <class F>
std::string InputErrorOf(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// A file's bytes ("" when it cannot be read).
inline std::string Slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

#ifdef SEMLOC_BINARY
// Runs the semloc binary with `args`; its exit status, stdout and stderr into *out
// (through dir/stdout.txt).
inline int Semloc(const std::string& args, const std::filesystem::path& dir, std::string* out) {
  const std::string cmd = std::string(SEMLOC_BINARY) + " " + args + " > " + (dir / "stdout.txt").string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  *out = Slurp(dir / "stdout.txt");
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}
#endif

// A 10 x 8 m room with one of each class; camera, features, IMU, odometry and laser.
inline std::string RoomScenarioYaml() {
  return R"(name: room
seed: 7
duration: 6
world:
  walls:
    - {points: [[0, 0], [10, 0], [10, 8], [0, 8], [0, 0]], height: 3.0}
  objects:
    - {class: door,   x: 0.0, y: 2.0, yaw: 1.5708, size: [0.9, 0.05, 2.1]}
    - {class: window, x: 5.0, y: 8.0, z: 0.9, yaw: 0.0, size: [1.5, 0.05, 1.2]}
    - {class: board,  x: 10.0, y: 4.0, z: 0.9, yaw: 1.5708, size: [2.0, 0.05, 1.2]}
    - {class: table,  x: 3.0, y: 4.0, yaw: 0.0, size: [1.2, 0.6, 0.75]}
    - {class: chair,  x: 7.0, y: 3.0, yaw: 0.0, size: [0.45, 0.45, 0.9]}
trajectory:
  waypoints: [[1, 1], [9, 1], [9, 7], [1, 7]]
  speed: 0.8
  loop: true
  camera_height: 1.2
sensors:
  camera: {rate: 15, width: 960, height: 480}
  features: {}
  imu: {rate: 200}
  odometry: {rate: 20}
  laser: {rate: 10, beams: 181}
localization: {}
expect: {}
)";
}

}  // namespace semloc::testing
