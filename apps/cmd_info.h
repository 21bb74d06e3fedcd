// apps/cmd_info.h — `contactplan info TASK`: degrees of freedom, bodies and start contacts.
#pragma once

#include <CLI/CLI.hpp>

namespace contactplan::cli {

// Registers the subcommand; its exit code is written to *exit_code when it runs.
void RegisterInfoCommand(CLI::App* app, int* exit_code);

}  // namespace contactplan::cli
