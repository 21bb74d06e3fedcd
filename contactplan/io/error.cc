#include "contactplan/io/error.h"

#include <utility>

namespace contactplan::io {
namespace {

// "FILE:LINE: field 'F': EXPECTED", omitting the parts that are unknown.
std::string FormatInputError(const std::string& file, const std::string& field,
                             const std::string& expected, int line) {
  std::string message;
  if (!file.empty()) {
    message += file;
    if (line >= 0) message += ":" + std::to_string(line);
    message += ": ";
  }
  if (!field.empty()) message += "field '" + field + "': ";
  message += expected;
  return message;
}

}  // namespace

InputError::InputError(std::string file, std::string field, std::string expected, int line)
    : std::runtime_error(FormatInputError(file, field, expected, line)),
      file_(std::move(file)),
      field_(std::move(field)),
      expected_(std::move(expected)),
      line_(line) {}

}  // namespace contactplan::io
