// mpmctl: the command-line client of mpm-service. For now: `mpmctl run` (local engine).
#include <CLI/CLI.hpp>

#include "cli/run_command.h"

int main(int argc, char** argv) {
  CLI::App app{"mpmctl: run MLS-MPM simulations and fetch their frames", "mpmctl"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "mpmctl 0.1.0");
  mpm::cli::RunOptions run_options;
  CLI::App* run = mpm::cli::AddRunCommand(&app, &run_options);
  CLI11_PARSE(app, argc, argv);
  if (run->parsed()) return mpm::cli::RunLocal(run_options);
  return 1;
}
