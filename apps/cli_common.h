// apps/cli_common.h
//
// Shared pieces of the contactplan subcommands: the task argument with its --set overrides, and the
// exit-code convention (0 success, 1 a run that did not succeed, 2 bad input).
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "contactplan/model/model.h"

namespace contactplan::cli {

constexpr int kExitSuccess = 0;
constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;

struct TaskArgs {
  std::string path;
  std::vector<std::string> overrides;  // --set key.path=value
};

// Adds the positional TASK argument and --set to `command`.
void AddTaskOptions(CLI::App* command, TaskArgs* args);

// Parses the task with its overrides and loads its model (throws io::InputError).
std::shared_ptr<const model::Model> LoadTaskModel(const TaskArgs& args);

// Runs `body`, mapping io::InputError to a message on stderr and exit 2, and any other exception
// to a message and exit 1. Returns the exit code.
int RunCommand(const std::function<int()>& body);

}  // namespace contactplan::cli
