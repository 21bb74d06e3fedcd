#include "contactplan/io/json_eigen.h"

#include <cmath>

namespace contactplan::io {

nlohmann::json NumberOrNull(double x) {
  return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json();
}

nlohmann::json ToJson(const Eigen::Ref<const Eigen::VectorXd>& v) {
  nlohmann::json array = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) array.push_back(NumberOrNull(v[i]));
  return array;
}

nlohmann::json MatrixToJson(const Eigen::Ref<const Eigen::MatrixXd>& M) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < M.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < M.cols(); ++j) row.push_back(NumberOrNull(M(i, j)));
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace contactplan::io
