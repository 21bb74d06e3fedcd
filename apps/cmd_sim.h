// apps/cmd_sim.h — `contactplan sim TASK`: roll out the CQDC step from the task's start.
#pragma once

#include <CLI/CLI.hpp>

namespace contactplan::cli {

void RegisterSimCommand(CLI::App* app, int* exit_code);

}  // namespace contactplan::cli
