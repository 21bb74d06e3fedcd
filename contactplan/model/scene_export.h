// contactplan/model/scene_export.h
//
// The scene of a Model as JSON, for pages and tools that draw it without MuJoCo (viewer/,
// docs/result-format.md "scene" and "frames").
//
// SceneJson lists every geom of the mjModel with its pose X_BG in its body B (position, unit
// quaternion w first), its MuJoCo size triple and colour, and every mesh with its vertices (in the
// mesh frame, which MuJoCo has already folded into X_BG) and triangles. BodyPosesJson gives, per
// configuration q, the world pose X_WB of every geom-carrying body, so that X_WG = X_WB X_BG.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <vector>

#include "contactplan/model/model.h"

namespace contactplan::model {

// {"geoms": [{"name", "body", "type", "size": [3], "pos": [3], "quat": [4], "rgba": [4], "group",
//   "mesh" (index into "meshes"; mesh geoms only)}], "meshes": [{"name", "vertices": [x0, y0, z0,
//   x1, …], "faces": [i0, j0, k0, …]}], "gravity": [3] (Model::gravity, world frame)}. "type" is
//   one of plane, hfield, sphere, capsule,
// ellipsoid, cylinder, box, mesh. "rgba" is the geom's colour, or its material's when the geom
// keeps MuJoCo's default colour (MuJoCo's own rendering rule).
nlohmann::json SceneJson(const Model& model);

// Names of the bodies that carry at least one geom, in body-id order (the world body "world" when
// it carries geoms): the rows of every BodyPosesJson frame.
std::vector<std::string> GeomBodyNames(const Model& model);

// {"bodies": GeomBodyNames, "poses": [per q: [per body: [x, y, z, qw, qx, qy, qz]]]}: the world
// pose X_WB of each geom-carrying body after mj_kinematics at q (contactplan coordinates, mapped by
// Model::ToQpos through Data::SetConfiguration). Throws io::InputError for a q of the wrong size.
nlohmann::json BodyPosesJson(const Model& model, Data& data, const std::vector<Eigen::VectorXd>& q);

}  // namespace contactplan::model
