// Minimal CSV reading and writing for semloc's own dataset files: comma separated,
// one header line, no quoting (no field of ours contains a comma). Every parse error
// names the file and 1-based line.
#pragma once

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace semloc {

class CsvReader {
 public:
  // Opens path and checks that the header equals expected_header (the column names).
  // Pass an empty expected_header to accept any header (then see header()).
  CsvReader(std::string path, const std::vector<std::string>& expected_header);

  // Reads the next data row; false at the end. Blank lines are errors.
  bool Next();

  int line() const { return line_; }
  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }
  size_t size() const { return fields_.size(); }
  // Requires exactly n columns in the current row.
  void ExpectColumns(size_t n) const;

  double Double(size_t column) const;  // may be NaN or Inf: the caller decides
  long long Int(size_t column) const;
  const std::string& String(size_t column) const { return fields_.at(column); }

  [[noreturn]] void Fail(const std::string& what) const;

 private:
  std::string path_;
  std::ifstream in_;  // read a line at a time: memory does not grow with the file
  std::string row_;
  int line_ = 0;
  std::vector<std::string> header_;
  std::vector<std::string> fields_;
};

// std::filesystem's exists / is_directory / is_regular_file without their exception: a
// path the system cannot even look up (a name too long, a component that is not a
// directory) is simply not there. The throwing overloads turned such a user-given path
// into std::terminate (found by tests/fuzz/sweep: a scenario name of 300 characters).
bool PathExists(const std::filesystem::path& path);
bool IsDirectory(const std::filesystem::path& path);
bool IsRegularFile(const std::filesystem::path& path);

// Appends to a string buffer with printf formatting; the writer owns the file.
void AppendF(std::string* out, const char* format, ...) __attribute__((format(printf, 2, 3)));

// Reads a whole file; throws InputError naming the file when it cannot.
std::string ReadFile(const std::string& path);

}  // namespace semloc
