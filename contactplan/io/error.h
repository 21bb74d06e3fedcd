// contactplan/io/error.h
//
// Errors that cross layer boundaries. Bad input (a missing file, malformed YAML/XML, an unknown
// joint, a NaN, a wrong vector length) is an InputError naming the file, the field and what was
// expected; the CLI maps it to exit code 2. Solver failures are reported through result status
// enums, not exceptions.
#pragma once

#include <stdexcept>
#include <string>

namespace contactplan::io {

class InputError : public std::runtime_error {
 public:
  // `file` may be empty (input from the command line); `line` < 0 when unknown.
  InputError(std::string file, std::string field, std::string expected, int line = -1);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& expected() const { return expected_; }
  int line() const { return line_; }

 private:
  std::string file_;
  std::string field_;
  std::string expected_;
  int line_;
};

}  // namespace contactplan::io
