// cdpr: the single command-line entry point. Subcommands are registered in commands.cpp.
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
