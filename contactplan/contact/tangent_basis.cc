#include "contactplan/contact/tangent_basis.h"

#include <Eigen/Geometry>
#include <cmath>

namespace contactplan::contact {

void TangentBasis(const Eigen::Vector3d& n_W, Eigen::Vector3d* t1_W, Eigen::Vector3d* t2_W) {
  int axis = 0;
  for (int k = 1; k < 3; ++k) {
    if (std::abs(n_W[k]) < std::abs(n_W[axis])) axis = k;
  }
  *t1_W = Eigen::Vector3d::Unit(axis).cross(n_W).normalized();
  *t2_W = n_W.cross(*t1_W);
}

bool PlanarTangentBasis(const Eigen::Vector3d& n_W, Eigen::Vector3d* t1_W, Eigen::Vector3d* t2_W) {
  if (std::abs(n_W.z()) > kInPlaneTolerance) {
    TangentBasis(n_W, t1_W, t2_W);
    return false;
  }
  *t1_W = Eigen::Vector3d(-n_W.y(), n_W.x(), 0.0).normalized();
  *t2_W = n_W.cross(*t1_W);
  return true;
}

}  // namespace contactplan::contact
