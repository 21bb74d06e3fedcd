// python/src/bindings.h
//
// The pieces of the `_contactplan` extension module (python/contactplan/_contactplan.pyi documents
// the Python side). Each Bind* function adds one layer's classes and functions to the module;
// module.cc calls them in dependency order and installs the error translation.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>

#include "contactplan/model/model.h"

namespace contactplan::python {

// Python's `Task`: a parsed task file with its loaded model (the TaskSpec is model->task()).
struct TaskHandle {
  std::shared_ptr<const model::Model> model;
};

// Python's `Model`: shares the immutable C++ Model (pybind11 holders cannot point to const).
struct ModelHandle {
  std::shared_ptr<const model::Model> model;
};

// The shared C++ Model of a Python Model or Task; throws io::InputError(field) for anything else.
std::shared_ptr<const model::Model> ModelOf(const pybind11::object& object, const char* field);

void BindModel(pybind11::module_& m);  // Task, Model and their records.
void BindSim(pybind11::module_& m);    // SimulatorOptions, Simulator, results, MuJoCo execution.
void BindPlan(pybind11::module_& m);   // plan(): local planning validated in MuJoCo.

}  // namespace contactplan::python
