// contactplan/io/json_eigen.h
//
// Eigen ↔ JSON for machine-written results: a vector is an array of numbers, a matrix a row-major
// array of rows. Non-finite entries are written as null (JSON has no NaN).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

namespace contactplan::io {

// x, or null when x is not finite.
nlohmann::json NumberOrNull(double x);
nlohmann::json ToJson(const Eigen::Ref<const Eigen::VectorXd>& v);
nlohmann::json MatrixToJson(const Eigen::Ref<const Eigen::MatrixXd>& M);

}  // namespace contactplan::io
