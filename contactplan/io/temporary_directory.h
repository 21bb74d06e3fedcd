// contactplan/io/temporary_directory.h
//
// A fresh directory under the system's temporary directory, removed with everything in it on
// destruction (by return or by exception).
#pragma once

#include <filesystem>
#include <string>

namespace contactplan::io {

class TemporaryDirectory {
 public:
  // Creates <temp>/<prefix>XXXXXX (mkdtemp); throws std::runtime_error when it cannot.
  explicit TemporaryDirectory(const std::string& prefix);
  ~TemporaryDirectory();
  TemporaryDirectory(const TemporaryDirectory&) = delete;
  TemporaryDirectory& operator=(const TemporaryDirectory&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace contactplan::io
