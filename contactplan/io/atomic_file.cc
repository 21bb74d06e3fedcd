#include "contactplan/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "contactplan/io/error.h"

namespace contactplan::io {

std::string ReadFile(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path, "file", "expected a readable regular file (not found)");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw InputError(path, "file",
                     "expected a readable file (" + std::string(strerror(errno)) + ")");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  std::string tmp = path + ".tmp.XXXXXX";
  const int fd = mkstemp(tmp.data());
  if (fd < 0)
    throw std::runtime_error("cannot create temporary file for " + path + ": " + strerror(errno));
  size_t written = 0;
  while (written < contents.size()) {
    const ssize_t n = write(fd, contents.data() + written, contents.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string reason = strerror(errno);
      close(fd);
      unlink(tmp.c_str());
      throw std::runtime_error("cannot write " + path + ": " + reason);
    }
    written += static_cast<size_t>(n);
  }
  if (fsync(fd) != 0 || close(fd) != 0) {
    const std::string reason = strerror(errno);
    unlink(tmp.c_str());
    throw std::runtime_error("cannot flush " + path + ": " + reason);
  }
  chmod(tmp.c_str(), 0644);
  if (rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string reason = strerror(errno);
    unlink(tmp.c_str());
    throw std::runtime_error("cannot rename onto " + path + ": " + reason);
  }
}

}  // namespace contactplan::io
