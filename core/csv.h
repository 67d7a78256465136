// Minimal CSV reading and writing for semloc's own dataset files: comma separated,
// one header line, no quoting (no field of ours contains a comma). Every parse error
// names the file and 1-based line.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>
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
  std::string text_;
  size_t pos_ = 0;
  int line_ = 0;
  std::vector<std::string> header_;
  std::vector<std::string> fields_;
};

// Appends to a string buffer with printf formatting; the writer owns the file.
void AppendF(std::string* out, const char* format, ...) __attribute__((format(printf, 2, 3)));

// Writes text to path via a temporary file and rename, so a failure never leaves a
// half-written file. Throws InputError when the file cannot be written.
void WriteFileAtomically(const std::string& path, std::string_view text);

// Reads a whole file; throws InputError naming the file when it cannot.
std::string ReadFile(const std::string& path);

}  // namespace semloc
