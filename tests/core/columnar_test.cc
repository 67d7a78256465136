// The columnar file under sensors.bin: every number reads back as the double the CSV
// text of it would read as, every column type round-trips over several chunks, and a
// damaged or cut file is an error naming it, never a crash or a silent value.
#include "core/columnar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <unistd.h>

#include "core/error.h"

namespace semloc {
namespace {
namespace fs = std::filesystem;

double ViaText(double v, const char* format, int digits) {
  char text[400];
  std::snprintf(text, sizeof text, format, digits, v);
  return std::strtod(text, nullptr);
}

// Bit for bit: -0 and 0 differ, and NaN equals NaN.
bool SameBits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0 || (std::isnan(a) && std::isnan(b)); }

std::vector<double> HardValues() {
  std::vector<double> v = {0.0, 1.0, -1.0, 0.5, 0.0625, 1.0625, -2.0625, 0.1875, 2.5e-4, 0.0005, 0.0015, 9.9995,
                           9.99999999, 0.099999999, 1e-7, 4.5e-8, 123456.789, 2147483648.0, 1e15, 3e-300, 9.81,
                           0.1, 0.3, 1e22, 5e-324};
  for (double p = 1e-15; p < 1e16; p *= 10) {  // the neighbours of powers of ten
    v.push_back(p), v.push_back(std::nextafter(p, 0.0)), v.push_back(std::nextafter(p, 1e300));
    v.push_back(-p);
  }
  std::mt19937_64 rng(7);
  for (int i = 0; i < 200000; ++i) {
    const double mag = std::pow(10.0, std::uniform_real_distribution<double>(-12, 12)(rng));
    double x = std::uniform_real_distribution<double>(-1, 1)(rng) * mag;
    if (i % 4 == 0) x = static_cast<float>(x);  // laser ranges are floats
    if (i % 7 == 0) x = std::round(x * 16) / 16;  // ties of %.3f: an odd multiple of 1/16
    v.push_back(x);
  }
  return v;
}

TEST(Columnar, FixedDigitsAreWhatPrintfPrints) {
  long checked = 0;
  for (int digits : {0, 3, 4, 6, 7}) {
    for (double v : HardValues()) {
      int64_t n;
      if (!FixedDigits(v, digits, &n)) {
        // Only what the integer cannot hold: -0, or too many digits.
        const double text = ViaText(v, "%.*f", digits);
        EXPECT_TRUE((text == 0 && std::signbit(text)) ||
                    std::fabs(v) * std::pow(10.0, digits) >= 0x1p52 * 0.99)
            << v << " %." << digits << "f";
        continue;
      }
      ASSERT_TRUE(SameBits(static_cast<double>(n) / std::pow(10.0, digits), ViaText(v, "%.*f", digits)))
          << v << " %." << digits << "f -> " << n;
      ++checked;
    }
  }
  EXPECT_GT(checked, 700000);  // of 1 000 000: the rest have too many digits or print as -0
}

TEST(Columnar, SignificantDigitsAreWhatPrintfPrints) {
  long checked = 0;
  for (double v : HardValues()) {
    int64_t m;
    int e;
    if (!SignificantDigits(v, 9, &m, &e)) {
      EXPECT_TRUE(v == 0 || std::fabs(v) >= 1e9 * 0.99 || std::fabs(v) < 1e-13) << v;
      continue;
    }
    ASSERT_TRUE(SameBits(static_cast<double>(m) / std::pow(10.0, e), ViaText(v, "%.*g", 9))) << v << " -> " << m << "e-" << e;
    ++checked;
  }
  EXPECT_GT(checked, 150000);
}

class ColumnarFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("semloc_columnar_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string Path(const char* name) const { return (dir_ / name).string(); }

  static std::vector<StreamSpec> Streams() {
    return {{"a", {{"k", {ColumnType::kInt, 0}}, {"x", {ColumnType::kFixed, 3}}, {"name", {ColumnType::kString, 0}}}},
            {"b", {{"g", {ColumnType::kSignificant, 9}}, {"y", {ColumnType::kFixed, 6}}}},
            {"empty", {{"z", {ColumnType::kFixed, 2}}}}};
  }
  // 150 000 rows of a (three chunks of at most 65 536), 1000 of b, none of empty.
  std::string WriteSample(std::vector<double>* xs, std::vector<double>* gs) {
    const std::string path = Path("s.bin");
    ColumnarWriter w(path, Streams());
    std::mt19937_64 rng(3);
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    const char* names[] = {"door", "board", "window"};
    for (int i = 0; i < 150000; ++i) {
      double x = std::uniform_real_distribution<double>(-50, 50)(rng);
      if (i == 10) x = nan;
      if (i == 11) x = -inf;
      if (i == 12) x = -0.0001;  // prints "-0.000"
      if (i == 13) x = 1e300;    // too many digits for the integer
      w.Int(0, i % 1000 == 999 ? std::numeric_limits<long long>::min() : i * 3LL);
      w.Double(0, x);
      w.String(0, names[i % 3]);
      w.EndRow(0);
      xs->push_back(x);
      if (i < 1000) {
        const double g = i == 5 ? inf : std::uniform_real_distribution<double>(-20, 20)(rng) * std::pow(10.0, i % 7 - 3);
        w.Double(1, g), w.Double(1, i * 0.01), w.EndRow(1);
        gs->push_back(g);
      }
    }
    w.Finish();
    return path;
  }

  fs::path dir_;
};

TEST_F(ColumnarFile, EveryColumnTypeReadsBackAsItsCsvText) {
  std::vector<double> xs, gs;
  const std::string path = WriteSample(&xs, &gs);
  ColumnarReader r(path);
  ASSERT_EQ(r.streams().size(), 3u);
  EXPECT_EQ(r.Find("b"), 1);
  EXPECT_EQ(r.Find("c"), -1);
  EXPECT_EQ(r.Rows(0), 150000u);
  EXPECT_EQ(r.Rows(2), 0u);
  ColumnarReader::Cursor a = r.Open(0);
  const char* names[] = {"door", "board", "window"};
  for (int i = 0; i < 150000; ++i) {
    ASSERT_TRUE(a.Next()) << i;
    ASSERT_EQ(a.Int(0), i % 1000 == 999 ? std::numeric_limits<long long>::min() : i * 3LL) << i;
    ASSERT_TRUE(SameBits(a.Double(1), ViaText(xs[i], "%.*f", 3))) << i << ": " << xs[i] << " read " << a.Double(1);
    ASSERT_EQ(a.String(2), names[i % 3]);
  }
  EXPECT_FALSE(a.Next());
  EXPECT_EQ(a.row(), 150000u);
  ColumnarReader::Cursor b = r.Open(1);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_TRUE(b.Next());
    ASSERT_TRUE(SameBits(b.Double(0), ViaText(gs[i], "%.*g", 9))) << i;
    ASSERT_TRUE(SameBits(b.Double(1), ViaText(i * 0.01, "%.*f", 6))) << i;
  }
  EXPECT_FALSE(b.Next());
  EXPECT_FALSE(r.Open(2).Next());
  // The size: 150 000 rows of three fields in well under the CSV's 2.8 MB.
  EXPECT_LT(fs::file_size(path), 1100000u);
}

// Reads every row of every stream.
void ReadEverything(const std::string& path) {
  ColumnarReader r(path);
  for (int s = 0; s < static_cast<int>(r.streams().size()); ++s) {
    ColumnarReader::Cursor c = r.Open(s);
    while (c.Next()) {
    }
  }
}

std::string Message(const std::string& path) {
  try {
    ReadEverything(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_F(ColumnarFile, ADamagedOrCutFileIsAnErrorNamingIt) {
  std::vector<double> xs, gs;
  const std::string path = WriteSample(&xs, &gs);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto variant = [&](const char* name, const std::string& content) {
    std::ofstream(Path(name), std::ios::binary) << content;
    return Path(name);
  };
  // A flipped byte inside the first chunk's data: its CRC-32.
  std::string flipped = bytes;
  flipped[200] = static_cast<char>(flipped[200] ^ 0x40);
  EXPECT_NE(Message(variant("flip.bin", flipped)).find("chunk at byte 8: damaged (CRC-32 mismatch)"), std::string::npos)
      << Message(Path("flip.bin"));
  // Cut short anywhere: the footer no longer frames an index.
  for (size_t cut : {bytes.size() - 1, bytes.size() / 2, size_t{40}, size_t{3}}) {
    const std::string m = Message(variant("cut.bin", bytes.substr(0, cut)));
    EXPECT_NE(m.find(Path("cut.bin")), std::string::npos) << cut << ": " << m;
    EXPECT_TRUE(m.find("cut short") != std::string::npos || m.find("no SEMLOCB1 header") != std::string::npos) << m;
  }
  // A flipped byte in the index.
  std::string index = bytes;
  index[bytes.size() - 30] = static_cast<char>(index[bytes.size() - 30] ^ 1);
  EXPECT_NE(Message(variant("index.bin", index)).find("index"), std::string::npos);
  EXPECT_NE(Message(variant("text.bin", "frame,t\n0,0.0\n")).find("not a semloc binary dataset file"),
            std::string::npos);
  EXPECT_NE(Message(Path("absent.bin")).find("cannot open file"), std::string::npos);
  // Every single-byte flip of a small file is an error: each byte is under a CRC-32 or
  // checked against another.
  {
    ColumnarWriter w(Path("small.bin"), Streams());
    for (int i = 0; i < 20; ++i) w.Int(0, i), w.Double(0, i * 0.5), w.String(0, "x"), w.EndRow(0);
    w.Finish();
  }
  std::string small;
  {
    std::ifstream in(Path("small.bin"), std::ios::binary);
    small.assign(std::istreambuf_iterator<char>(in), {});
  }
  int errors = 0;
  for (size_t i = 0; i < small.size(); ++i) {
    std::string d = small;
    d[i] = static_cast<char>(d[i] ^ 0x10);
    errors += !Message(variant("one.bin", d)).empty();
  }
  EXPECT_EQ(errors, static_cast<int>(small.size()));
}

TEST_F(ColumnarFile, AWriteFailureIsAnInputError) {
  EXPECT_THROW(ColumnarWriter(Path("no/such/dir/s.bin"), Streams()), InputError);
}

}  // namespace
}  // namespace semloc
