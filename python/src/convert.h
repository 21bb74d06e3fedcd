// python/src/convert.h
//
// Conversions between numpy arrays and the Eigen types of the C++ API, and between the API's enums
// and the strings Python sees.
//
// Inputs: any array-like of numbers is accepted (converted to float64, one copy). The shape is
// checked here, so a malformed argument raises contactplan.InputError (a ValueError) naming the
// argument instead of pybind11's TypeError from overload resolution; lengths and values
// (finiteness, quaternion norms) are checked by the C++ layers with their own messages.
//
// Outputs: every array handed to Python is a new C-contiguous float64 numpy array that owns its
// memory: one copy out of the simulator's reused result buffers, none afterwards (attribute access
// returns the same array object).
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "contactplan/io/error.h"
#include "contactplan/model/task.h"
#include "contactplan/sim/randomized.h"
#include "contactplan/sim/step_problem.h"

namespace contactplan::python {

// A 1-D array of numbers; throws io::InputError(field) for any other shape or non-numbers.
Eigen::VectorXd ToVector(const pybind11::handle& object, const std::string& field);

// The rows of a 2-D array with `cols` columns (rows ≥ 0): U (T × n_r) → u_0 … u_{T−1}.
std::vector<Eigen::VectorXd> ToRows(const pybind11::handle& object, const std::string& field,
                                    int cols);

// The 2-D slices of a 3-D array (N × rows × cols): a batch of input sequences.
std::vector<std::vector<Eigen::VectorXd>> ToBatch(const pybind11::handle& object,
                                                  const std::string& field, int cols);

// An optional argument or option value converted as pybind11 converts a typed argument; throws
// io::InputError(field, expected) instead of pybind11's cast_error (a RuntimeError) when it
// cannot be, e.g. samples="x".
template <typename T>
T CastValue(const pybind11::handle& value, const std::string& field, const std::string& expected) {
  try {
    return value.cast<T>();
  } catch (const pybind11::cast_error&) {
    throw io::InputError("", field, expected);
  }
}

// New C-contiguous float64 arrays holding a copy of the argument.
pybind11::array_t<double> ToVectorArray(const Eigen::Ref<const Eigen::VectorXd>& v);
pybind11::array_t<double> ToMatrixArray(const Eigen::Ref<const Eigen::MatrixXd>& m);
pybind11::array_t<double> ToVectorArray(const std::vector<double>& v);
// Stacks vectors of length `cols` as the rows of a (rows.size() × cols) array.
pybind11::array_t<double> StackRows(const std::vector<Eigen::VectorXd>& rows, int cols);

// Enum ↔ string; the parsers throw io::InputError(field) naming the accepted values.
const char* ToString(model::StepMode mode);
const char* ToString(sim::ConeModel cone);
const char* ToString(model::ConeModel cone);
const char* ToString(sim::GradientEstimator estimator);
model::StepMode ParseStepMode(const std::string& text, const std::string& field);
sim::ConeModel ParseConeModel(const std::string& text, const std::string& field);
sim::GradientEstimator ParseEstimator(const std::string& text, const std::string& field);

// A Python value as YAML text for a task override: bool → true/false, numbers (inf/nan as
// .inf/.nan), None → null, str verbatim (it is YAML text), lists/tuples → [a, b], dicts → {k: v}.
std::string ToYaml(const pybind11::handle& value, const std::string& field);

}  // namespace contactplan::python
