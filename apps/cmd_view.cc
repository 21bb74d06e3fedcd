#include "apps/cmd_view.h"

#include <filesystem>
#include <iostream>
#include <memory>
#include <vector>

#include "apps/cli_common.h"
#include "apps/plots.h"
#include "apps/view_page.h"
#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"

namespace contactplan::cli {
namespace {

struct ViewArgs {
  std::string result;
  std::string out;
  std::string plots;
};

int RunView(const ViewArgs& args) {
  const nlohmann::json result = ReadResultFile(args.result);
  const std::string out =
      args.out.empty() ? (std::filesystem::path(args.result).parent_path() / "plan.html").string()
                       : args.out;
  WritePage(result, args.result, out);
  std::cout << "wrote " << out << "\n";
  if (!args.plots.empty()) {
    std::vector<std::string> written;
    try {
      written = WritePlots(result, args.plots);
    } catch (const nlohmann::json::exception& e) {
      throw io::InputError(args.result, "result",
                           "the fields the plots read (" + std::string(e.what()) + ")");
    }
    for (const std::string& path : written) std::cout << "wrote " << path << "\n";
  }
  return kExitSuccess;
}

}  // namespace

nlohmann::json ReadResultFile(const std::string& path) {
  const std::string text = io::ReadFile(path);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw io::InputError(path, "json",
                         "a complete JSON document (" + std::string(e.what()) + ", file of " +
                             std::to_string(text.size()) + " bytes)");
  }
}

void RegisterViewCommand(CLI::App* app, int* exit_code) {
  auto* command = app->add_subcommand(
      "view", "Write the self-contained 3D playback page of a plan result (result.json)");
  auto args = std::make_shared<ViewArgs>();
  command->add_option("RESULT", args->result, "result.json written by `contactplan plan`")
      ->required();
  command->add_option("-o,--out", args->out, "Page to write (default: plan.html beside RESULT)");
  command->add_option(
      "--plots", args->plots,
      "Also write cost.svg, error.svg (and plan.svg) into this directory (gnuplot)");
  command->callback(
      [args, exit_code]() { *exit_code = RunCommand([&]() { return RunView(*args); }); });
}

}  // namespace contactplan::cli
