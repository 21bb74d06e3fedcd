// apps/cli_common.h
//
// Shared pieces of the contactplan subcommands: the task argument with its --set overrides, and the
// exit-code convention (0 success, 1 a run that did not succeed, 2 bad input).
#pragma once

#include <CLI/CLI.hpp>
#include <Eigen/Core>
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

// Whether the whole of `token` is one finite number (std::stod); *value receives it.
bool ParseFiniteNumber(const std::string& token, double* value);

// Parses numbers separated by spaces or commas ("0.1, 0 0.2"); throws io::InputError(field) for a
// token that is not a finite number or, when expected_size ≥ 0, for the wrong count.
Eigen::VectorXd ParseVector(const std::string& text, const std::string& field, int expected_size);

// Reads a CSV of commands, one row of `columns` numbers per step ('#' starts a comment line; a
// first line none of whose entries starts like a number is a header). Throws
// io::InputError(path, "inputs", …, line).
std::vector<Eigen::VectorXd> ReadInputsCsv(const std::string& path, int columns);

// The `bench` command of `app` (created on first use): each benchmark adds a subcommand to it.
CLI::App* BenchCommand(CLI::App* app);

// The q-quantile of `values` by the nearest-rank rule (the median: the lower middle value of an
// even count); NaN for no values.
double Quantile(std::vector<double> values, double q);

// Runs `body`, mapping io::InputError to a message on stderr and exit 2, and any other exception
// to a message and exit 1. Returns the exit code.
int RunCommand(const std::function<int()>& body);

}  // namespace contactplan::cli
