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

// Options structs validate themselves (`bool IsValid(std::string* error) const`, Ceres'
// pattern); a class that takes one passes it through this, which throws
// std::invalid_argument("Violated constraint: ...") when it is invalid, however the
// struct was made. Readers of user input check IsValid first and report an InputError.
// For IsValid: *error (when given) = "Violated constraint: <scope>.<constraint>"; false.
inline bool ViolatedConstraint(std::string* error, const std::string& scope, const std::string& constraint) {
  if (error) *error = "Violated constraint: " + scope + "." + constraint;
  return false;
}

template <class Options>
const Options& CheckedOptions(const Options& options) {
  std::string error;
  if (!options.IsValid(&error)) throw std::invalid_argument(error);
  return options;
}

}  // namespace semloc
