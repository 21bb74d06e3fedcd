#include "python/src/convert.h"

#include <cmath>

#include "contactplan/io/error.h"

namespace py = pybind11;

namespace contactplan::python {
namespace {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using InputArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

std::string ShapeString(const InputArray& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(a.shape(i));
  }
  return s + (a.ndim() == 1 ? ",)" : ")");
}

// The argument as a C-contiguous float64 array of `ndim` dimensions (the last one `cols` long
// when cols ≥ 0).
InputArray ToInputArray(const py::handle& object, const std::string& field, int ndim, int cols,
                        const std::string& shape) {
  InputArray a = InputArray::ensure(object);
  if (!a) throw io::InputError("", field, "expected an array of numbers of shape " + shape);
  if (a.ndim() != ndim || (cols >= 0 && a.shape(ndim - 1) != cols)) {
    throw io::InputError("", field,
                         "expected an array of shape " + shape + ", got shape " + ShapeString(a));
  }
  return a;
}

}  // namespace

Eigen::VectorXd ToVector(const py::handle& object, const std::string& field) {
  const InputArray a = ToInputArray(object, field, 1, -1, "(n,)");
  return Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
}

std::vector<Eigen::VectorXd> ToRows(const py::handle& object, const std::string& field, int cols) {
  const InputArray a = ToInputArray(object, field, 2, cols, "(T, " + std::to_string(cols) + ")");
  const Eigen::Map<const RowMatrixXd> m(a.data(), a.shape(0), cols);
  std::vector<Eigen::VectorXd> rows(static_cast<size_t>(a.shape(0)));
  for (Eigen::Index k = 0; k < m.rows(); ++k) rows[static_cast<size_t>(k)] = m.row(k).transpose();
  return rows;
}

std::vector<std::vector<Eigen::VectorXd>> ToBatch(const py::handle& object,
                                                  const std::string& field, int cols) {
  const InputArray a = ToInputArray(object, field, 3, cols, "(N, T, " + std::to_string(cols) + ")");
  const py::ssize_t n = a.shape(0), steps = a.shape(1);
  std::vector<std::vector<Eigen::VectorXd>> batch(static_cast<size_t>(n));
  for (py::ssize_t i = 0; i < n; ++i) {
    // Pointer arithmetic, not a.data(i, 0, 0): that index is out of range when T = 0.
    const Eigen::Map<const RowMatrixXd> m(a.data() + i * steps * cols, steps, cols);
    auto& rows = batch[static_cast<size_t>(i)];
    rows.resize(static_cast<size_t>(steps));
    for (Eigen::Index k = 0; k < steps; ++k) rows[static_cast<size_t>(k)] = m.row(k).transpose();
  }
  return batch;
}

py::array_t<double> ToVectorArray(const Eigen::Ref<const Eigen::VectorXd>& v) {
  py::array_t<double> a(v.size());
  Eigen::Map<Eigen::VectorXd>(a.mutable_data(), v.size()) = v;
  return a;
}

py::array_t<double> ToMatrixArray(const Eigen::Ref<const Eigen::MatrixXd>& m) {
  py::array_t<double> a({m.rows(), m.cols()});
  Eigen::Map<RowMatrixXd>(a.mutable_data(), m.rows(), m.cols()) = m;
  return a;
}

py::array_t<double> ToVectorArray(const std::vector<double>& v) {
  return ToVectorArray(
      Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size())));
}

py::array_t<double> StackRows(const std::vector<Eigen::VectorXd>& rows, int cols) {
  const auto n = static_cast<py::ssize_t>(rows.size());
  py::array_t<double> a({n, static_cast<py::ssize_t>(cols)});
  Eigen::Map<RowMatrixXd> m(a.mutable_data(), n, cols);
  for (py::ssize_t k = 0; k < n; ++k) m.row(k) = rows[static_cast<size_t>(k)].transpose();
  return a;
}

const char* ToString(model::StepMode mode) {
  return mode == model::StepMode::kExact ? "exact" : "smoothed";
}

const char* ToString(sim::ConeModel cone) {
  return cone == sim::ConeModel::kPyramid ? "pyramid" : "icecream";
}

const char* ToString(model::ConeModel cone) {
  return cone == model::ConeModel::kPyramid ? "pyramid" : "icecream";
}

const char* ToString(sim::GradientEstimator estimator) {
  return estimator == sim::GradientEstimator::kZerothOrder ? "zeroth_order" : "first_order";
}

model::StepMode ParseStepMode(const std::string& text, const std::string& field) {
  if (text == "smoothed") return model::StepMode::kSmoothed;
  if (text == "exact") return model::StepMode::kExact;
  throw io::InputError("", field, "expected 'smoothed' or 'exact', got '" + text + "'");
}

sim::ConeModel ParseConeModel(const std::string& text, const std::string& field) {
  if (text == "icecream") return sim::ConeModel::kIcecream;
  if (text == "pyramid") return sim::ConeModel::kPyramid;
  throw io::InputError("", field, "expected 'icecream' or 'pyramid', got '" + text + "'");
}

sim::GradientEstimator ParseEstimator(const std::string& text, const std::string& field) {
  if (text == "first_order") return sim::GradientEstimator::kFirstOrder;
  if (text == "zeroth_order") return sim::GradientEstimator::kZerothOrder;
  throw io::InputError("", field, "expected 'first_order' or 'zeroth_order', got '" + text + "'");
}

std::string ToYaml(const py::handle& value, const std::string& field) {
  if (value.is_none()) return "null";
  if (PyBool_Check(value.ptr())) return value.ptr() == Py_True ? "true" : "false";
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  // A 0-d array is a scalar: its Python value.
  if (py::isinstance<py::array>(value) && py::reinterpret_borrow<py::array>(value).ndim() == 0) {
    return ToYaml(value.attr("item")(), field);
  }
  if (py::isinstance<py::array>(value) || py::isinstance<py::list>(value) ||
      py::isinstance<py::tuple>(value)) {
    std::string s = "[";
    bool first = true;
    for (const py::handle item : value) {
      if (!first) s += ", ";
      first = false;
      s += ToYaml(item, field);
    }
    return s + "]";
  }
  if (py::isinstance<py::dict>(value)) {
    std::string s = "{";
    bool first = true;
    for (const auto& item : py::reinterpret_borrow<py::dict>(value)) {
      if (!first) s += ", ";
      first = false;
      s += ToYaml(item.first, field) + ": " + ToYaml(item.second, field);
    }
    return s + "}";
  }
  if (PyFloat_Check(value.ptr())) {
    const double x = value.cast<double>();
    if (std::isnan(x)) return ".nan";
    if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
    return py::repr(py::float_(x));
  }
  if (PyLong_Check(value.ptr()) || PyIndex_Check(value.ptr())) {
    PyObject* index = PyNumber_Index(value.ptr());
    if (index == nullptr) throw py::error_already_set();
    return py::str(py::reinterpret_steal<py::object>(index));
  }
  if (PyNumber_Check(value.ptr()))
    return ToYaml(py::float_(py::reinterpret_borrow<py::object>(value)), field);
  throw io::InputError("", field,
                       "expected a bool, number, string, list or dict, got " +
                           std::string(py::str(py::type::handle_of(value).attr("__name__"))));
}

}  // namespace contactplan::python
