// contactplan: command-line entry point. Each subcommand lives in apps/cmd_<name>.cc.
#include <CLI/CLI.hpp>
#include <iostream>

#include "apps/cli_common.h"
#include "apps/cmd_conic.h"
#include "apps/cmd_info.h"
#include "apps/cmd_plan.h"
#include "apps/cmd_sim.h"
#include "apps/cmd_view.h"

int main(int argc, char** argv) {
  CLI::App app{"contactplan: contact-rich manipulation planning"};
  app.set_version_flag("--version", std::string("contactplan ") + CONTACTPLAN_VERSION);
  app.require_subcommand(1);
  int exit_code = contactplan::cli::kExitSuccess;
  contactplan::cli::RegisterInfoCommand(&app, &exit_code);
  contactplan::cli::RegisterSimCommand(&app, &exit_code);
  contactplan::cli::RegisterConicCommands(&app, &exit_code);
  contactplan::cli::RegisterPlanCommands(&app, &exit_code);
  contactplan::cli::RegisterViewCommand(&app, &exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return contactplan::cli::kExitBadInput;
  }
  return exit_code;
}
