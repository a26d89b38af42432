// formation._core: the compiled part of the Python package formation (see python/formation/__init__.py).
#include <cstdlib>
#include <cstring>

#include "common.hpp"

namespace formation::python {

void bindTune(py::module_& m);  // tune (tune.cpp)

void bindIntrospection(py::module_& m) {
  // CPython reads a builtin function's signature (inspect.signature, help) from the start of its
  // internal doc, `NAME(SIGNATURE)\n--\n\n`; pybind11 writes its own typed signature line
  // there instead. formation/__init__.py rewrites each function's doc once at import through
  // this (the function record's doc, as pybind11 itself replaces it when an overload is added).
  m.def("_set_internal_doc", [](py::handle f, const std::string& doc) {
    py::handle h = py::detail::get_function(f);
    if (!h || !PyCFunction_Check(h.ptr())) throw py::type_error("_set_internal_doc: not a function of the module");
    py::handle self = PyCFunction_GET_SELF(h.ptr());
    if (!self || !py::isinstance<py::capsule>(self) ||
        !py::detail::is_function_record_capsule(py::reinterpret_borrow<py::capsule>(self)))
      throw py::type_error("_set_internal_doc: not a pybind11 function");
    auto* func = reinterpret_cast<PyCFunctionObject*>(h.ptr());
    std::free(const_cast<char*>(func->m_ml->ml_doc));
    func->m_ml->ml_doc = PYBIND11_COMPAT_STRDUP(doc.c_str());
  }, py::arg("function"), py::arg("doc"));
}

}  // namespace formation::python

PYBIND11_MODULE(_core, m) {
  m.doc() =
      "formation: RBF-BSMC formation control of quadrotors (Bui & Phung, Robotica 2024) and its baselines.\n"
      "The compiled core; import the package `formation`, which re-exports everything here.";
  // The CMake project's version (CMakeLists.txt), the one source of setup.py's and the
  // installed metadata's version too.
  m.attr("__version__") = FORMATION_PYTHON_VERSION;
  formation::python::bindLibrary(m);
  formation::python::bindControllers(m);
  formation::python::bindProgram(m);
  formation::python::bindFly(m);
  formation::python::bindTune(m);
  formation::python::bindIntrospection(m);
}
