// contactplan/model/task.h
//
// A task file (YAML, documented in docs/task-format.md) names a model file, which joints are the
// robot and their position-controller stiffness K_r, which bodies are objects, the contact and step
// parameters, the start configuration, the goal with its tolerances, planner options and a seed.
// ParseTaskFile validates every field and throws io::InputError naming the file, the field path,
// the line and what was expected; it never returns a partially valid TaskSpec.
#pragma once

#include <yaml-cpp/yaml.h>

#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "contactplan/io/error.h"

namespace contactplan::model {

enum class StepMode { kSmoothed, kExact };
enum class ConeModel { kIcecream, kPyramid };

struct FrictionOverride {
  std::string a, b;  // Geom or body names; a body name stands for all of its geoms.
  double mu = 0.0;
};

struct ContactSpec {
  double detection_distance = 0.03;  // δ [m]: pairs with signed distance φ < δ are candidates.
  bool robot_environment = false;    // Also robot–environment pairs (never robot self-pairs).
  std::vector<std::pair<std::string, std::string>> exclude;  // Geom or body name pairs.
  std::vector<FrictionOverride>
      friction;  // μ for a pair; otherwise max of the geoms' μ (MuJoCo rule).
};

struct SimSpec {
  double h = 0.1;  // Step [s].
  StepMode mode = StepMode::kSmoothed;
  ConeModel cone = ConeModel::kIcecream;
  double kappa = 100.0;  // Barrier weight of the smoothed step.
  double mass_scale =
      1.0;  // ε rule multiplier: max eig(M_o) ε mass_scale = min(h² K_r); 0 freezes.
  std::optional<std::vector<double>> gravity;  // [m/s²]; the model's <option gravity> when absent.
  double randomized_sigma = 0.1;  // Std. dev. of u samples for randomized smoothing [rad or m].
  int randomized_samples = 100;
};

struct GoalSpec {
  std::string object;                             // Body name of the object the goal is for.
  std::optional<std::vector<double>> position;    // [x, y] planar, [x, y, z] free.
  std::optional<double> yaw;                      // Rotation about world z [rad].
  std::optional<std::vector<double>> quaternion;  // [w, x, y, z] (free objects).
  double position_tolerance_m = 0.01;
  double orientation_tolerance_deg = 2.0;
};

struct TaskSpec {
  std::string file;  // Path of the task file ("" when built in memory).
  std::string name;
  std::string model_file;  // Resolved against the task file's directory.
  std::vector<std::string> robot_joints;
  std::vector<double> stiffness;  // K_r, one per robot joint [N·m/rad or N/m].
  std::vector<std::string> objects;
  ContactSpec contact;
  SimSpec sim;
  std::vector<double> start_q_r;                             // Empty: the model's qpos0.
  std::map<std::string, std::vector<double>> start_objects;  // Object body → its coordinates.
  std::optional<GoalSpec> goal;
  YAML::Node planner;  // Kept as written; each planner validates its own options.
  int seed = 0;

  // Where each field came from, for the errors found after parsing (Model::Load, the planners).
  YAML::Node document;               // The file's YAML with the overrides applied (null in memory).
  std::set<std::string> overridden;  // Key paths an override set or created.

  // The io::InputError for `field` (a path as in the messages: "robot.joints[3]",
  // "start.objects.ball"): named after the `--set KEY` that gave the field or an enclosing one,
  // else after the file, at the line of the field or of its closest enclosing field.
  io::InputError FieldError(const std::string& field, const std::string& expected) const;
};

// Parses `path`; `overrides` are "key.path=value" strings (value in YAML syntax, e.g. "[0, 0.1]")
// applied to the document before validation, as the CLI's --set does.
TaskSpec ParseTaskFile(const std::string& path, const std::vector<std::string>& overrides = {});

// Same, from YAML text; `file` names the source in error messages and anchors relative paths.
TaskSpec ParseTaskText(const std::string& text, const std::string& file,
                       const std::vector<std::string>& overrides = {});

}  // namespace contactplan::model
