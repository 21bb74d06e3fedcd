// contactplan/plan/local/goal_set.h
//
// Seeded random goal generators (tasks/goals/*.yaml) for benchmarking the local planners:
//
//   task: ../planar_pusher_box.yaml   # resolved against the goal-set file's directory
//   set: ["sim.gravity=[0, 0, -9.81]"]  # optional: task overrides (--set strings) of this set
//   generator: planar_pose            # planar_pose | planar_yaw | rotation
//   position_radius_m: 0.3            # planar_pose: goal position uniform in the disk of this
//                                     #   radius around the start position
//   yaw_range_deg: 60                 # planar_pose, planar_yaw: yaw = start yaw + U(−r, r)
//   max_angle_deg: 45                 # rotation: quat = exp(θ a / 2) ⊗ quat_start, a uniform
//                                     #   on the unit sphere, θ ~ U(0, max]
//
// Goal i of seed s draws from a generator seeded by (s, i) alone, so goal sets are reproducible and
// a prefix of a larger set. Components the generator does not draw keep the start's value. Each
// goal is returned as task-file overrides (--set strings: goal.position=[…], goal.yaw=…,
// goal.quaternion=[…], and goal.yaw=null before a quaternion when the task's goal has a yaw), to be
// applied after the set's own (`set`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "contactplan/model/model.h"

namespace contactplan::plan {

enum class GoalGenerator { kPlanarPose, kPlanarYaw, kRotation };

struct GoalSet {
  std::string file;                         // The goal-set file.
  std::string task_file;                    // Resolved path of its task.
  std::vector<std::string> task_overrides;  // `set`: applied to the task before each goal's.
  GoalGenerator generator = GoalGenerator::kPlanarPose;
  double position_radius_m = 0.0;
  double yaw_range_deg = 0.0;
  double max_angle_deg = 0.0;
};

// Throws io::InputError(path, field, expected, line) for a path that is not a readable file (a
// directory included), malformed YAML, or a missing or malformed field (a non-scalar key or value
// where a name is expected included).
GoalSet ParseGoalSet(const std::string& path);

// The overrides of goal `index` for `model` (built from the goal set's task with its
// task_overrides); throws io::InputError(goal-set file, "generator") when the generator does not
// fit the goal object's kind (planar generators need a planar object, rotation a free one).
std::vector<std::string> GoalOverrides(const GoalSet& set, const model::Model& model, uint64_t seed,
                                       int index);

}  // namespace contactplan::plan
