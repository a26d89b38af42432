#pragma once
// Shared by the translation units of the Python module formation._core.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <formation/formation.hpp>

namespace formation::sim {
struct Scenario;
struct UavRun;
}  // namespace formation::sim

namespace formation::python {

namespace py = pybind11;

void bindLibrary(py::module_& m);      // vehicle, plant, gains, trajectories, wind (library.cpp)
void bindControllers(py::module_& m);  // UavModel/UavData/step per controller (controllers.cpp)
void bindProgram(py::module_& m);      // scenarios, run, batch (program.cpp and program_*.cpp)
void bindIntrospection(py::module_& m);  // _set_text_signature for formation/__init__.py (module.cpp)
void bindFly(py::module_& m);          // Vehicle, Controller, fly (fly.cpp)

/// The scenario of a formation.Scenario (program_scenario.cpp); TypeError naming `what` otherwise.
const sim::Scenario& scenarioOf(py::handle scenario, const char* what);

/// One run's traces as Result.traces gives them (program_results.cpp): the columns and the (N, 3) arrays.
py::dict tracesOf(const sim::UavRun& run);

}  // namespace formation::python
