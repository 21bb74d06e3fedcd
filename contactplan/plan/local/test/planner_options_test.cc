// The planner section's errors name the option, and the file and line it was written on, or the
// --set option that gave it; values out of range or not finite are rejected at parse time, not
// later under an internal name.
#include "contactplan/plan/local/planner_options.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "contactplan/io/atomic_file.h"
#include "contactplan/io/error.h"
#include "contactplan/plan/local/test/plan_test_util.h"

namespace contactplan::plan {
namespace {

std::string PusherTaskFile() { return SourceDir() + "/tasks/planar_pusher_box.yaml"; }

// The pusher task with its `planner: {}` replaced by `section` (which starts on the line that
// PlannerLine() returns).
std::string PusherTaskText(const std::string& section) {
  std::string text = io::ReadFile(PusherTaskFile());
  const size_t at = text.find("planner: {}");
  EXPECT_NE(at, std::string::npos);
  return text.replace(at, std::string("planner: {}").size(), section);
}

int PlannerLine() {
  const std::string text = io::ReadFile(PusherTaskFile());
  const size_t at = text.find("planner: {}");
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

// Expects ParsePlannerOptions to fail on field `field`; returns the error.
io::InputError ExpectError(const std::string& section, const std::string& field,
                           const std::vector<std::string>& overrides = {}) {
  try {
    ParsePlannerOptions(model::ParseTaskText(PusherTaskText(section), PusherTaskFile(), overrides));
  } catch (const io::InputError& e) {
    EXPECT_EQ(e.field(), field) << section << ": " << e.what();
    return e;
  }
  ADD_FAILURE() << section << ": expected an InputError for " << field;
  return io::InputError("", "", "");
}

TEST(PlannerOptions, ValuesOutOfRangeNameTheOptionAndItsLine) {
  struct Case {
    std::string option;  // "key: value", written on the line after "planner:".
    std::string field;
  };
  const std::vector<Case> cases = {
      {"trust_radius: -1", "planner.trust_radius"},
      {"running_weight: -1", "planner.running_weight"},
      {"input_weight: .inf", "planner.input_weight"},
      {"kappa_start: .inf", "planner.kappa_start"},
      {"kappa_end: .nan", "planner.kappa_end"},
      {"kappa_iterations: -1", "planner.kappa_iterations"},
      {"max_command_offset: .inf", "planner.max_command_offset"},
      {"accept_ratio: 0", "planner.accept_ratio"},
      {"accept_ratio: 0.5", "planner.accept_ratio"},
      {"time_limit_s: .inf", "planner.time_limit_s"},
      {"mpc_time_limit_s: -1", "planner.mpc_time_limit_s"},
      {"horizon: [1]", "planner.horizon"},
      {"horizon: 0", "planner.horizon"},
      {"steps: 0", "planner.steps"},
      {"stop_tolerance_scale: 0", "planner.stop_tolerance_scale"},
      {"stop_tolerance_scale: 1.5", "planner.stop_tolerance_scale"},
      {"stop_tolerance_scale: .nan", "planner.stop_tolerance_scale"},
      {"iterations_per_step: 0", "planner.iterations_per_step"},
      {"accepted_per_step: -1", "planner.accepted_per_step"},
      {"solver_tolerance: 2", "planner.solver_tolerance"},
      {"bogus: 1", "planner.bogus"},
      {"model: taylor", "planner.model"},
  };
  for (const Case& c : cases) {
    const io::InputError e = ExpectError("planner:\n  " + c.option, c.field);
    EXPECT_EQ(e.file(), PusherTaskFile()) << c.option;
    EXPECT_EQ(e.line(), PlannerLine() + 1) << c.option << ": " << e.what();
  }
}

TEST(PlannerOptions, StructuralErrorsAreInputErrors) {
  ExpectError("planner:\n  horizon: 3\n  horizon: 4", "planner.horizon");
  ExpectError("planner:\n  ? [a]\n  : 1", "planner");
  ExpectError("planner: [1, 2]", "planner");
}

TEST(PlannerOptions, OverriddenOptionsNameTheSetOption) {
  for (const std::string assignment :
       {"planner.horizon=[1]", "planner.bogus=1", "planner.running_weight=-1"}) {
    const std::string key = assignment.substr(0, assignment.find('='));
    const io::InputError e = ExpectError("planner: {}", key, {assignment});
    EXPECT_EQ(e.file(), "--set " + key) << e.what();
  }
}

TEST(PlannerOptions, AcceptedValuesReachTheOptions) {
  const PlannerOptions options = ParsePlannerOptions(model::ParseTaskText(
      PusherTaskText(
          "planner:\n  accept_ratio: 0.01\n  iterations_per_step: 2\n  accepted_per_step: 1\n"
          "  stop_tolerance_scale: 0.4"),
      PusherTaskFile()));
  EXPECT_EQ(options.mpc.stop_tolerance_scale, 0.4);
  EXPECT_EQ(options.mpc.trajopt.accept_ratio, 0.01);
  EXPECT_EQ(options.trajopt.accept_ratio, 0.01);
  EXPECT_EQ(options.mpc.trajopt.max_iterations, 2);
  // accepted_per_step is MPC's: the trajopt planner runs its iterations.
  EXPECT_EQ(options.mpc.trajopt.max_accepted_iterations, 1);
  EXPECT_EQ(options.trajopt.max_accepted_iterations, 0);
}

TEST(PlannerOptions, SolverToleranceSetsTheTolerancesAndTheRefinementTarget) {
  const PlannerOptions options = ParsePlannerOptions(
      model::ParseTaskText(PusherTaskText("planner:\n  solver_tolerance: 1e-5"), PusherTaskFile()));
  for (const opt::SolverOptions& solver : {options.trajopt.solver, options.mpc.trajopt.solver}) {
    EXPECT_EQ(solver.tol_feas, 1e-5);
    EXPECT_EQ(solver.tol_gap_rel, 1e-5);
    EXPECT_EQ(solver.tol_gap_abs, 1e-5);
    EXPECT_DOUBLE_EQ(solver.refinement_reltol, 1e-8);
  }
  // A tolerance so tight that 1e-3 of it is below the solver's own target keeps the solver's.
  const PlannerOptions tight = ParsePlannerOptions(model::ParseTaskText(
      PusherTaskText("planner:\n  solver_tolerance: 1e-12"), PusherTaskFile()));
  EXPECT_EQ(tight.trajopt.solver.refinement_reltol, opt::SolverOptions().refinement_reltol);
}

}  // namespace
}  // namespace contactplan::plan
