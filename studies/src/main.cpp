// cdpr: the single command-line entry point. Each studies/src/cmd_*.cpp registers its subcommand
// (see cli.hpp); errors other than command-line ones end here with exit status 1.
#include <cstdio>
#include <exception>
#include <string>

#include "cli.hpp"

int main(int argc, char** argv) {
  try {
    return cdpr::cli::dispatch(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cdpr: error: %s\n", e.what());
    return 1;
  }
}
