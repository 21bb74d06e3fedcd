// contactplan/testing/source_dir.h
//
// The repository root for tests: CONTACTPLAN_SOURCE_DIR, which ctest sets; unset, every path
// under the returned name fails to open (so a test run outside ctest fails on its paths rather
// than on a null pointer).
#pragma once

#include <cstdlib>
#include <string>

namespace contactplan::testing {

inline std::string SourceDir() {
  const char* dir = std::getenv("CONTACTPLAN_SOURCE_DIR");
  return dir != nullptr ? dir : "CONTACTPLAN_SOURCE_DIR-is-unset";
}

}  // namespace contactplan::testing
