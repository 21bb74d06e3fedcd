// Shared helpers of the local planning tests: loading a benchmark task with overrides.
#pragma once

#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/model/model.h"

namespace contactplan::plan {

inline std::shared_ptr<const model::Model> LoadTask(
    const std::string& name, const std::vector<std::string>& overrides = {}) {
  const std::string path =
      std::string(std::getenv("CONTACTPLAN_SOURCE_DIR")) + "/tasks/" + name + ".yaml";
  return model::Model::Load(model::ParseTaskFile(path, overrides));
}

}  // namespace contactplan::plan
