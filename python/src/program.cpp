// The program's level: scenario files (the strict loader of src/scenario.hpp), runs with the
// same numbers as formation_sim (src/simulation.hpp), its CSV columns (src/output.hpp) and
// batch campaigns (src/batch.hpp). Column names and numbers come from the same code that
// writes formation_sim's files, so a column added there appears here with no change.
// The parts are in program_support.cpp, program_scenario.cpp, program_results.cpp and
// program_batch.cpp (program.hpp).
#include "program.hpp"

namespace formation::python {

void bindProgram(py::module_& m) {
  bindErrorTypes(m);
  bindScenario(m);
  bindResults(m);
  bindBatch(m);
  m.def("parse_csv", [](const std::string& text) { return toDict(csvColumns(text)); }, py::arg("text"),
        "Parses CSV text as the module reads formation_sim's files: column -> numpy array.");
}

}  // namespace formation::python
