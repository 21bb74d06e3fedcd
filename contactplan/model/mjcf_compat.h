// contactplan/model/mjcf_compat.h
//
// Loads an MJCF or URDF file with MuJoCo 2.2.2 (mj_loadXML). Newer MJCF that 2.2.2 rejects is
// mapped where the meaning is preserved, and reported otherwise, with the file, element and line:
//
//   <option integrator="implicitfast">   → "implicit" (same implicit damping, full Jacobian)
//   <position … dampratio="…">           → error: 2.2.2 has no dampratio (give kv)
//   <size memory="…">                    → error: 2.2.2 sizes the arena with nstack
//
// The main file and every <include> it reaches are checked; mapped files are written to a temporary
// directory that mirrors the model directory through symbolic links, so assets resolve unchanged.
#pragma once

#include <mujoco/mujoco.h>

#include <string>

namespace contactplan::model {

// Returns a model the caller frees with mj_deleteModel. Throws io::InputError(path, `field`, …)
// for a missing file, malformed XML, or an unsupported construct.
mjModel* LoadMujocoModel(const std::string& path, const std::string& field = "model");

}  // namespace contactplan::model
