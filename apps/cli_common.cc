#include "apps/cli_common.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "contactplan/io/atomic_file.h"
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

namespace {

// The tokens of `text` separated by spaces, tabs and commas (a '\r' counts as a space).
std::vector<std::string> Tokens(const std::string& text) {
  std::string normalized = text;
  for (char& c : normalized) c = (c == ',' || c == '\t' || c == '\r') ? ' ' : c;
  std::istringstream stream(normalized);
  std::vector<std::string> tokens;
  for (std::string token; stream >> token;) tokens.push_back(token);
  return tokens;
}

// Returns false when a token is not a finite number (*bad_token receives it).
bool SplitNumbers(const std::string& text, std::vector<double>* values, std::string* bad_token) {
  for (const std::string& token : Tokens(text)) {
    double value = 0.0;
    if (!ParseFiniteNumber(token, &value)) {
      *bad_token = token;
      return false;
    }
    values->push_back(value);
  }
  return true;
}

// Whether `token` starts like a number (std::stod reads a prefix of it: "1", "nan", "0.1x",
// "1e999").
bool StartsLikeNumber(const std::string& token) {
  try {
    std::stod(token);
  } catch (const std::invalid_argument&) {
    return false;
  } catch (const std::out_of_range&) {
  }
  return true;
}

// A header line: it has tokens and none starts like a number ("u0, u1"; a line with "nan",
// "0.1x" or "1e999" is a data row with a bad entry).
bool IsHeader(const std::string& text) {
  const std::vector<std::string> tokens = Tokens(text);
  return !tokens.empty() && std::none_of(tokens.begin(), tokens.end(), StartsLikeNumber);
}

}  // namespace

bool ParseFiniteNumber(const std::string& token, double* value) {
  size_t used = 0;
  try {
    *value = std::stod(token, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == token.size() && std::isfinite(*value);
}

Eigen::VectorXd ParseVector(const std::string& text, const std::string& field, int expected_size) {
  std::vector<double> values;
  std::string bad;
  if (!SplitNumbers(text, &values, &bad)) {
    throw io::InputError("", field, "expected finite numbers, got '" + bad + "'");
  }
  if (expected_size >= 0 && static_cast<int>(values.size()) != expected_size) {
    throw io::InputError("", field,
                         "expected " + std::to_string(expected_size) + " numbers, got " +
                             std::to_string(values.size()));
  }
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

std::vector<Eigen::VectorXd> ReadInputsCsv(const std::string& path, int columns) {
  std::istringstream in(io::ReadFile(path));
  std::vector<Eigen::VectorXd> rows;
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos ||
        line[line.find_first_not_of(" \t")] == '#') {
      continue;
    }
    std::vector<double> values;
    std::string bad;
    if (!SplitNumbers(line, &values, &bad)) {
      if (number == 1 && IsHeader(line)) continue;
      throw io::InputError(path, "inputs", "expected finite numbers, got '" + bad + "'", number);
    }
    if (static_cast<int>(values.size()) != columns) {
      throw io::InputError(path, "inputs",
                           "expected " + std::to_string(columns) + " commands per row, got " +
                               std::to_string(values.size()),
                           number);
    }
    rows.push_back(Eigen::Map<const Eigen::VectorXd>(values.data(), columns));
  }
  if (rows.empty()) throw io::InputError(path, "inputs", "expected at least one row of commands");
  return rows;
}

CLI::App* BenchCommand(CLI::App* app) {
  const std::vector<CLI::App*> existing =
      app->get_subcommands([](const CLI::App* sub) { return sub->get_name() == "bench"; });
  if (!existing.empty()) return existing.front();
  CLI::App* bench = app->add_subcommand("bench", "Benchmarks against peer solvers and simulators");
  bench->require_subcommand(1);
  return bench;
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

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const size_t rank = static_cast<size_t>(std::ceil(q * static_cast<double>(values.size())));
  return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

}  // namespace contactplan::cli
