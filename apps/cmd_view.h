// apps/cmd_view.h — `contactplan view RESULT.json -o plan.html`: the self-contained playback page
// of a result (apps/view_page.h, docs/viewer.md). Bad input (not JSON, truncated, another
// result-format version, a geom naming a mesh the scene lacks) exits 2 with the reason.
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>

namespace contactplan::cli {

// Reads and parses a result file; throws io::InputError(path, "json", …) naming the byte offset
// where the text stops being JSON (a truncated file included).
nlohmann::json ReadResultFile(const std::string& path);

void RegisterViewCommand(CLI::App* app, int* exit_code);

}  // namespace contactplan::cli
