#include "apps/cli_common.h"

#include <iostream>

#include "contactplan/io/error.h"

namespace contactplan::cli {

void AddTaskOptions(CLI::App* command, TaskArgs* args) {
  command->add_option("TASK", args->path, "Task file (YAML, see docs/task-format.md)")->required();
  command->add_option("--set", args->overrides,
                      "Override a task field: key.path=value (YAML value), repeatable");
}

std::shared_ptr<const model::Model> LoadTaskModel(const TaskArgs& args) {
  return model::Model::Load(model::ParseTaskFile(args.path, args.overrides));
}

int RunCommand(const std::function<int()>& body) {
  try {
    return body();
  } catch (const io::InputError& e) {
    std::cerr << "contactplan: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "contactplan: error: " << e.what() << "\n";
    return kExitFailure;
  }
}

}  // namespace contactplan::cli
