// contactplan/model/mjcf_compat.h
//
// Loads an MJCF or URDF file with MuJoCo 2.2.2 (mj_loadXML). Newer MJCF that 2.2.2 rejects is
// mapped where the meaning is preserved, and reported otherwise, with the file, element and line:
//
//   <option integrator="implicitfast">   → "implicit" (same implicit damping, full Jacobian)
//   <position … dampratio="…">           → error: 2.2.2 has no dampratio; the message advises
//                                          <general biastype="affine" gainprm="kp"
//                                          biasprm="0 -kp -kv"/>
//   <size memory="…">                    → error: 2.2.2 sizes the arena with nstack
//
// The main file and every <include> it reaches are checked, XML comments skipped. As in MuJoCo
// 2.2.2, every <include file> (nested ones too) is the main file's directory + `file`; a missing
// one is an error at its line. When something is mapped, every reached file is copied, mapped,
// into a fresh temporary directory (removed before returning or throwing) and loaded from there:
// includes name the copies, relative compiler meshdir/texturedir are made absolute against the
// main file's directory, and the main copy starts with <compiler meshdir texturedir> set to that
// directory, so asset files resolve as from the original. The user's files are only read.
#pragma once

#include <mujoco/mujoco.h>

#include <string>

namespace contactplan::model {

// Returns a model the caller frees with mj_deleteModel. Throws io::InputError(path, `field`, …)
// for a missing file, malformed XML, or an unsupported construct.
mjModel* LoadMujocoModel(const std::string& path, const std::string& field = "model");

}  // namespace contactplan::model
