// formation._core: the compiled part of the Python package formation (see python/formation/__init__.py).
#include "common.hpp"

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "formation: RBF-BSMC formation control of quadrotors (Bui & Phung, Robotica 2024) and its baselines.\n"
      "The compiled core; import the package `formation`, which re-exports everything here.";
  m.attr("__version__") = std::to_string(FORMATION_VERSION_MAJOR) + "." + std::to_string(FORMATION_VERSION_MINOR) +
                          "." + std::to_string(FORMATION_VERSION_PATCH);
  formation::python::bindLibrary(m);
  formation::python::bindControllers(m);
  formation::python::bindProgram(m);
}
