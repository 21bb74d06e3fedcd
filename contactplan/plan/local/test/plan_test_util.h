// Shared helpers of the local planning tests: loading a benchmark task with overrides.
#pragma once

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/model/model.h"

namespace contactplan::plan {

// The repository (ctest sets CONTACTPLAN_SOURCE_DIR); unset, every path under it fails to open.
inline std::string SourceDir() {
  const char* dir = std::getenv("CONTACTPLAN_SOURCE_DIR");
  return dir != nullptr ? dir : "CONTACTPLAN_SOURCE_DIR-is-unset";
}

inline std::shared_ptr<const model::Model> LoadTask(
    const std::string& name, const std::vector<std::string>& overrides = {}) {
  const std::string path = SourceDir() + "/tasks/" + name + ".yaml";
  return model::Model::Load(model::ParseTaskFile(path, overrides));
}

}  // namespace contactplan::plan
