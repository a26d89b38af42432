// formation_sim: the batch simulation program. See README.md and INTERFACES.md.
#include "cli.hpp"

int main(int argc, char** argv) { return formation::sim::runMain(argc, argv); }
