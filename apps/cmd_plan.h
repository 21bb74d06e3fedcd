// apps/cmd_plan.h — `contactplan plan TASK --planner mpc|trajopt`: local planning validated in
// MuJoCo, writing DIR/result.json (docs/result-format.md); and `contactplan bench mpc`.
#pragma once

#include <CLI/CLI.hpp>

namespace contactplan::cli {

void RegisterPlanCommands(CLI::App* app, int* exit_code);

}  // namespace contactplan::cli
