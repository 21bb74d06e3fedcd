// The `_contactplan` extension module: the bindings of bind_model.cc, bind_sim.cc and bind_plan.cc,
// and the error contract of the Python API:
//
//   io::InputError (bad input)  → contactplan.InputError, a subclass of ValueError, with the C++
//                                 message and the attributes file, field, expected, line;
//   any other std::exception    → RuntimeError (pybind11's default translation);
//   a MuJoCo error (mju_error)  → RuntimeError: MuJoCo's default handler exits the process, so the
//                                 module installs one that throws (as MuJoCo's own compiler does
//                                 internally), unless the process already installed its own.
#include <mujoco/mujoco.h>
#include <pybind11/pybind11.h>

#include <stdexcept>
#include <string>

#include "contactplan/io/error.h"
#include "python/src/bindings.h"

namespace py = pybind11;

namespace contactplan::python {
namespace {

// The Python exception type; a new reference kept for the life of the process.
PyObject* input_error_type = nullptr;

void ThrowMujocoError(const char* message) {
  throw std::runtime_error(std::string("MuJoCo error: ") + message);
}

void TranslateInputError(std::exception_ptr error) {
  try {
    if (error) std::rethrow_exception(error);
  } catch (const io::InputError& e) {
    py::object instance = py::reinterpret_borrow<py::object>(input_error_type)(e.what());
    instance.attr("file") = e.file();
    instance.attr("field") = e.field();
    instance.attr("expected") = e.expected();
    instance.attr("line") = e.line();
    PyErr_SetObject(input_error_type, instance.ptr());
  }
}

}  // namespace
}  // namespace contactplan::python

PYBIND11_MODULE(_contactplan, m) {
  using namespace contactplan::python;  // NOLINT(build/namespaces): the module's own pieces.
  m.doc() =
      "contactplan: contact-rich manipulation planning on the convex quasi-dynamic contact\n"
      "(CQDC) model. Import the `contactplan` package rather than this extension.";
  m.attr("__version__") = CONTACTPLAN_VERSION;
  // Every docstring starts with the Python signature (help() would show `object` arguments).
  py::options options;
  options.disable_function_signatures();

  if (mju_user_error == nullptr) mju_user_error = &ThrowMujocoError;

  input_error_type =
      PyErr_NewExceptionWithDoc("contactplan.InputError",
                                "Bad input (a missing file, malformed YAML/XML, an unknown name, "
                                "a NaN, a wrong array shape or length). A ValueError whose "
                                "attributes file, field, expected and line locate the problem.",
                                PyExc_ValueError, nullptr);
  if (input_error_type == nullptr) throw py::error_already_set();
  m.attr("InputError") = py::reinterpret_borrow<py::object>(input_error_type);
  py::register_exception_translator(&TranslateInputError);

  BindModel(m);
  BindSim(m);
  BindPlan(m);
}
