#include "core/csv.h"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdarg>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace semloc {

bool PathExists(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::exists(path, ec);
}

bool IsDirectory(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::is_directory(path, ec);
}

bool IsRegularFile(const std::filesystem::path& path) {
  std::error_code ec;
  return std::filesystem::is_regular_file(path, ec);
}
namespace {
std::vector<std::string> Split(std::string_view line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.emplace_back(line.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + v[i];
  return s;
}
}  // namespace

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, 0, std::string("cannot open file: ") + std::strerror(errno));
  // A regular file is read straight into a string of its size: a string stream would hold
  // the text two or three times over at its peak.
  std::error_code ec;
  const auto size = std::filesystem::is_regular_file(path, ec) ? std::filesystem::file_size(path, ec) : 0;
  if (!ec && size > 0) {
    std::string text(size, '\0');
    in.read(text.data(), static_cast<std::streamsize>(size));
    if (in.bad() || static_cast<uintmax_t>(in.gcount()) != size) throw InputError(path, 0, "read error");
    if (in.peek() == std::ifstream::traits_type::eof()) return text;
    in.clear();  // the file grew while it was read: take the rest too
    std::ostringstream rest;
    rest << in.rdbuf();
    return text + rest.str();
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path, 0, "read error");
  return ss.str();
}

CsvReader::CsvReader(std::string path, const std::vector<std::string>& expected_header)
    : path_(std::move(path)), in_(path_, std::ios::binary) {
  if (!in_) throw InputError(path_, 0, std::string("cannot open file: ") + std::strerror(errno));
  if (IsDirectory(path_)) throw InputError(path_, 0, "cannot open file: Is a directory");
  if (!Next()) Fail("empty file: expected the header line '" + Join(expected_header) + "'");
  header_ = fields_;
  if (!expected_header.empty() && header_ != expected_header) {
    Fail("header is '" + Join(header_) + "', expected '" + Join(expected_header) + "'");
  }
}

bool CsvReader::Next() {
  if (!std::getline(in_, row_)) {
    if (in_.bad()) Fail("read error");
    return false;
  }
  std::string_view line(row_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  ++line_;
  if (line.empty()) Fail("blank line");
  fields_ = Split(line);
  return true;
}

void CsvReader::ExpectColumns(size_t n) const {
  if (fields_.size() != n) {
    Fail("expected " + std::to_string(n) + " columns, found " + std::to_string(fields_.size()));
  }
}

double CsvReader::Double(size_t column) const {
  const std::string& f = fields_.at(column);
  double value = 0;
  const char* first = f.data();
  if (!f.empty() && f[0] == '+') ++first;
  auto [ptr, ec] = std::from_chars(first, f.data() + f.size(), value);
  if (f.empty() || ec != std::errc() || ptr != f.data() + f.size()) {
    const std::string name = column < header_.size() ? header_[column] : std::to_string(column);
    Fail("column '" + name + "': expected a number, found '" + f + "'");
  }
  return value;
}

long long CsvReader::Int(size_t column) const {
  const std::string& f = fields_.at(column);
  long long value = 0;
  auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), value);
  if (f.empty() || ec != std::errc() || ptr != f.data() + f.size()) {
    const std::string name = column < header_.size() ? header_[column] : std::to_string(column);
    Fail("column '" + name + "': expected an integer, found '" + f + "'");
  }
  return value;
}

void CsvReader::Fail(const std::string& what) const { throw InputError(path_, line_, what); }

void AppendF(std::string* out, const char* format, ...) {
  char buffer[512];
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buffer, sizeof buffer, format, args);
  va_end(args);
  if (n < static_cast<int>(sizeof buffer)) {
    out->append(buffer, n);
    return;
  }
  std::string big(n + 1, '\0');
  va_start(args, format);
  std::vsnprintf(big.data(), big.size(), format, args);
  va_end(args);
  out->append(big.data(), n);
}

}  // namespace semloc
