// formation_sim: the batch simulation program. See README.md and INTERFACES.md.
#include <iostream>
#include <new>

#include "cli.hpp"
#include "options.hpp"
#include "text.hpp"

// Every command and every phase of it (options, loading, running, writing) ends here: memory
// exhausted while a scenario, a series file or a batch is loaded is reported as it is during the
// run ("out of memory", exit 1), never std::terminate (SIGABRT).
int main(int argc, char** argv) {
  try {
    return formation::sim::runMain(argc, argv);
  } catch (const std::bad_alloc&) {
    std::cerr << "formation_sim: error: out of memory\n";
  } catch (const std::exception& e) {
    std::cerr << "formation_sim: error: " << formation::sim::printable(formation::sim::shortened(e.what(), 360)) << "\n";
  } catch (...) {
    std::cerr << "formation_sim: error: an unknown exception\n";
  }
  return formation::sim::exit_other;
}
