#include "contactplan/model/scene_export.h"

#include <mujoco/mujoco.h>

#include <string>

namespace contactplan::model {
namespace {

const char* GeomTypeName(int type) {
  switch (type) {
    case mjGEOM_PLANE:
      return "plane";
    case mjGEOM_HFIELD:
      return "hfield";
    case mjGEOM_SPHERE:
      return "sphere";
    case mjGEOM_CAPSULE:
      return "capsule";
    case mjGEOM_ELLIPSOID:
      return "ellipsoid";
    case mjGEOM_CYLINDER:
      return "cylinder";
    case mjGEOM_BOX:
      return "box";
    case mjGEOM_MESH:
      return "mesh";
    default:
      return "unknown";
  }
}

// Name of object `id` (MuJoCo names body 0 "world"), or `fallback`#id when it has none.
std::string Name(const mjModel* m, mjtObj type, int id, const char* fallback) {
  const char* name = mj_id2name(m, type, id);
  if (name != nullptr) return name;
  return std::string(fallback) + "#" + std::to_string(id);
}

template <typename T>
nlohmann::json Array(const T* values, int n) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < n; ++i) out.push_back(values[i]);
  return out;
}

bool IsDefaultRgba(const float* rgba) {
  return rgba[0] == 0.5f && rgba[1] == 0.5f && rgba[2] == 0.5f && rgba[3] == 1.0f;
}

bool CarriesGeoms(const mjModel* m, int body) { return m->body_geomnum[body] > 0; }

}  // namespace

nlohmann::json SceneJson(const Model& model) {
  const mjModel* m = model.mj();
  nlohmann::json geoms = nlohmann::json::array();
  for (int g = 0; g < m->ngeom; ++g) {
    const int body = m->geom_bodyid[g];
    const float* rgba = m->geom_rgba + 4 * g;
    const int material = m->geom_matid[g];
    if (material >= 0 && IsDefaultRgba(rgba)) rgba = m->mat_rgba + 4 * material;
    nlohmann::json geom = {{"name", Name(m, mjOBJ_GEOM, g, "geom")},
                           {"body", Name(m, mjOBJ_BODY, body, "body")},
                           {"type", GeomTypeName(m->geom_type[g])},
                           {"size", Array(m->geom_size + 3 * g, 3)},
                           {"pos", Array(m->geom_pos + 3 * g, 3)},
                           {"quat", Array(m->geom_quat + 4 * g, 4)},
                           {"rgba", Array(rgba, 4)},
                           {"group", m->geom_group[g]}};
    if (m->geom_type[g] == mjGEOM_MESH) geom["mesh"] = m->geom_dataid[g];
    geoms.push_back(std::move(geom));
  }
  nlohmann::json meshes = nlohmann::json::array();
  for (int k = 0; k < m->nmesh; ++k) {
    meshes.push_back(
        {{"name", Name(m, mjOBJ_MESH, k, "mesh")},
         {"vertices", Array(m->mesh_vert + 3 * m->mesh_vertadr[k], 3 * m->mesh_vertnum[k])},
         {"faces", Array(m->mesh_face + 3 * m->mesh_faceadr[k], 3 * m->mesh_facenum[k])}});
  }
  const Eigen::Vector3d& g = model.gravity();
  return {
      {"geoms", std::move(geoms)}, {"meshes", std::move(meshes)}, {"gravity", {g[0], g[1], g[2]}}};
}

std::vector<std::string> GeomBodyNames(const Model& model) {
  const mjModel* m = model.mj();
  std::vector<std::string> names;
  for (int b = 0; b < m->nbody; ++b) {
    if (CarriesGeoms(m, b)) names.push_back(Name(m, mjOBJ_BODY, b, "body"));
  }
  return names;
}

nlohmann::json BodyPosesJson(const Model& model, Data& data,
                             const std::vector<Eigen::VectorXd>& q) {
  const mjModel* m = model.mj();
  nlohmann::json poses = nlohmann::json::array();
  for (size_t k = 0; k < q.size(); ++k) {
    model.CheckConfiguration(q[k], "q[" + std::to_string(k) + "]");
    data.SetConfiguration(q[k]);
    const mjData* d = data.mj();
    nlohmann::json frame = nlohmann::json::array();
    for (int b = 0; b < m->nbody; ++b) {
      if (!CarriesGeoms(m, b)) continue;
      const mjtNum* p = d->xpos + 3 * b;
      const mjtNum* quat = d->xquat + 4 * b;
      frame.push_back({p[0], p[1], p[2], quat[0], quat[1], quat[2], quat[3]});
    }
    poses.push_back(std::move(frame));
  }
  return {{"bodies", GeomBodyNames(model)}, {"poses", std::move(poses)}};
}

}  // namespace contactplan::model
