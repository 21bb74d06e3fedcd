// Shared helpers of the local planning tests: loading a benchmark task with overrides.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "contactplan/model/model.h"
#include "contactplan/testing/source_dir.h"

namespace contactplan::plan {

using contactplan::testing::SourceDir;

inline std::shared_ptr<const model::Model> LoadTask(
    const std::string& name, const std::vector<std::string>& overrides = {}) {
  const std::string path = SourceDir() + "/tasks/" + name + ".yaml";
  return model::Model::Load(model::ParseTaskFile(path, overrides));
}

}  // namespace contactplan::plan
