// apps/plots.h — static plots of a result for papers and READMEs, rendered by gnuplot (Debian
// gnuplot-nox): DIR/cost.svg (cost and trust radius per trust-region iteration), DIR/error.svg
// (the object's position and orientation error over time, predicted vs executed in MuJoCo) and,
// for a planar object, DIR/plan.svg (top view, world x-y, of the object and the robot bodies).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace contactplan::cli {

// Writes the plots of a version-2 result (docs/result-format.md) into `dir`, each atomically, and
// returns their paths. The data files and the gnuplot script go to a temporary directory that is
// removed afterwards. Throws std::runtime_error when gnuplot is not on PATH or fails (its message
// included).
std::vector<std::string> WritePlots(const nlohmann::json& result, const std::string& dir);

}  // namespace contactplan::cli
