// Errors at the boundaries (files, options, data). Libraries throw; only main()
// decides to exit. The message is "<file>:<line>: <what>" so editors can jump to it.
#pragma once

#include <stdexcept>
#include <string>

namespace semloc {

class InputError : public std::runtime_error {
 public:
  // line is 1-based; 0 means "the file as a whole".
  InputError(std::string file, int line, const std::string& what)
      : std::runtime_error(Format(file, line, what)), file_(std::move(file)), line_(line) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  static std::string Format(const std::string& file, int line, const std::string& what) {
    return line > 0 ? file + ":" + std::to_string(line) + ": " + what : file + ": " + what;
  }
  std::string file_;
  int line_;
};

}  // namespace semloc
