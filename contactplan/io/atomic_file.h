// contactplan/io/atomic_file.h
//
// Whole-file reads and atomic writes: a result is written to a temporary file in the destination's
// directory, flushed, and renamed over the destination, so a crash never leaves half a result.
#pragma once

#include <string>

namespace contactplan::io {

// Returns the contents of `path`; throws InputError (field "file") when it cannot be read.
std::string ReadFile(const std::string& path);

// Writes `contents` to `path` atomically, creating missing parent directories. Throws
// std::runtime_error naming the path on failure (the destination is then left untouched).
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace contactplan::io
