// The thin YAML layer: values, ranges, required keys, and every unused key an error
// naming file, line and the full key path; a command-line override names the command line.
#include "sim/world/yaml_section.h"

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <set>
#include <string>

#include "core/error.h"
#include "sim/world/scenario.h"
#include "test_util.h"

namespace semloc::sim {
namespace {

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(YamlSection, ReadsValuesAndKeepsDefaultsOfAbsentKeys) {
  const YAML::Node n = YAML::Load("a: 2.5\nb: 3\nc: true\nd: text\ne: [1, 2, 3]\nf: {g: 7}\n");
  YamlSection s(n, "top", "x.yaml");
  double a = 0, absent = 9;
  int b = 0;
  bool c = false;
  std::string d;
  Eigen::Vector3d e;
  s.Get("a", &a);
  s.Get("absent", &absent);
  s.Get("b", &b, 1);
  s.Get("c", &c);
  s.Get("d", &d);
  s.Get("e", &e);
  YamlSection f = s.Child("f");
  int g = 0;
  f.Get("g", &g);
  f.Finish();
  s.Finish();
  EXPECT_EQ(a, 2.5);
  EXPECT_EQ(absent, 9);
  EXPECT_EQ(b, 3);
  EXPECT_TRUE(c);
  EXPECT_EQ(d, "text");
  EXPECT_EQ(e, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(g, 7);
  EXPECT_TRUE(s.Has("a"));
  EXPECT_FALSE(s.Has("absent"));
}

TEST(YamlSection, ErrorsNameFileLineAndKeyPath) {
  const YAML::Node n = YAML::Load("rate: 15\nsub:\n  p: 1.5\n  q: fast\nextra: 1\n");
  EXPECT_EQ(ErrorOf([&] {
              YamlSection s(n, "sensors", "x.yaml");
              YamlSection sub = s.Child("sub");
              double p = 0;
              sub.GetProbability("p", &p);
            }),
            "x.yaml:3: key 'sensors.sub.p': expected a probability in [0, 1], found 1.5");
  EXPECT_NE(ErrorOf([&] {
              YamlSection s(n, "sensors", "x.yaml");
              double q = 0;
              s.Child("sub").Get("q", &q);
            }).find("x.yaml:4: key 'sensors.sub.q': expected a number, found 'fast'"),
            std::string::npos);
  // A key nobody read: Finish names it.
  EXPECT_NE(ErrorOf([&] {
              YamlSection s(n, "sensors", "x.yaml");
              double rate = 0;
              s.Get("rate", &rate, 0.0);
              s.Take("sub");
              s.Finish();
            }).find("x.yaml:5: key 'sensors.extra'"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] {
              YamlSection s(n, "sensors", "x.yaml");
              s.RequireString("missing");
            }).find("key 'sensors.missing'"),
            std::string::npos);
  // Set from the command line: the error says so instead of a file line.
  auto overridden = std::make_shared<const std::set<std::string>>(std::set<std::string>{"sensors.rate"});
  EXPECT_EQ(ErrorOf([&] {
              YamlSection s(n, "sensors", "x.yaml", overridden);
              int rate = 0;
              s.Get("rate", &rate, 20);
            }).substr(0, 22),
            "<command line --set>: ");
}

TEST(YamlSection, AKeyTwiceInOneMapIsAnErrorNamingBothLines) {
  const YAML::Node doc = YAML::Load("seed: 1\nsensors:\n  laser: {rate: 10}\n  odometry: {rate: 20}\n  laser: {rate: 5}\n");
  EXPECT_EQ(ErrorOf([&] { CheckNoDuplicateKeys(doc, "s.yaml"); }),
            "s.yaml:5: key 'sensors.laser' appears twice (first at line 3)");
  // The same key in two maps, and in the maps of a list, is no duplicate.
  const YAML::Node fine = YAML::Load("a: {rate: 1}\nb: {rate: 2}\nlist: [{x: 1}, {x: 2}]\n");
  EXPECT_EQ(ErrorOf([&] { CheckNoDuplicateKeys(fine, "f.yaml"); }), "");
  const YAML::Node listed = YAML::Load("list:\n  - {x: 1, x: 2}\n");
  EXPECT_EQ(ErrorOf([&] { CheckNoDuplicateKeys(listed, "l.yaml"); }), "l.yaml:2: key 'list[0].x' appears twice (first at line 2)");
}

}  // namespace
}  // namespace semloc::sim

namespace semloc::sim {
namespace {

// About 400 bytes whose aliases nest nine levels deep (each level ten of the one below):
// 10^9 nodes when walked. Refused in bounded time, in a scenario, a sweep and a --set
// value; so is a key twice in a --set value.
TEST(YamlSection, AnAliasBombIsRefusedInBoundedTime) {
  std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int k = 1; k <= 9; ++k) {
    bomb += "a" + std::to_string(k) + ": &a" + std::to_string(k) + " [";
    for (int i = 0; i < 10; ++i) bomb += (i ? ", *a" : "*a") + std::to_string(k - 1);
    bomb += "]\n";
  }
  const auto start = std::chrono::steady_clock::now();
  const std::string message = testing::InputErrorOf([&] { ParseScenario("name: bomb\n" + bomb, "bomb.yaml", {}); });
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2.0);
  EXPECT_NE(message.find("bomb.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("more than 1000000 nodes"), std::string::npos) << message;
  // In a --set value: seven levels of ten, 10^7 nodes.
  std::string seven = "[&b0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]";
  for (int k = 1; k < 7; ++k) {
    seven += ", &b" + std::to_string(k) + " [";
    for (int i = 0; i < 10; ++i) seven += (i ? ", *b" : "*b") + std::to_string(k - 1);
    seven += "]";
  }
  YAML::Node root = YAML::Load("name: x\n");
  const std::string set_bomb = testing::InputErrorOf([&] { ApplyOverride(root, "world.bomb=" + seven + "]"); });
  EXPECT_NE(set_bomb.find("<command line --set>: 'world.bomb': the document expands"), std::string::npos) << set_bomb;
  const std::string value = testing::InputErrorOf([&] { ApplyOverride(root, "world.twice={a: 1, a: 2}"); });
  EXPECT_NE(value.find("<command line --set>: 'world.twice': key 'a' appears twice"), std::string::npos) << value;
  EXPECT_NE(value.find("appears twice"), std::string::npos) << value;
  // A document of 10^6 nodes or less is read as ever: the bound is on expansion.
  std::string fine = "name: fine\nlist: [";
  for (int i = 0; i < 1000; ++i) fine += (i ? ", " : "") + std::to_string(i);
  EXPECT_EQ(testing::InputErrorOf([&] {
              YAML::Node root = YAML::Load(fine + "]\n");
              CheckNoDuplicateKeys(root, "fine.yaml");
            }),
            "");
}

}  // namespace
}  // namespace semloc::sim
