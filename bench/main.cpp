// sparring-bench: headless benchmarks for the engine, the optimizers and the controller.
#include <CLI/CLI.hpp>

#include "cli/cli_main.h"
#include "bench/control.h"
#include "bench/learning.h"
#include "bench/net.h"
#include "bench/optimize.h"
#include "bench/physics.h"

int main(int argc, char** argv) {
  CLI::App app{"sparring-bench: headless benchmarks of Sparring's physics, optimizers and controllers"};
  app.require_subcommand(1);
  sparring::bench::addPhysicsCommand(app);
  sparring::bench::addSceneCommand(app);
  sparring::bench::addRatesCommand(app);
  sparring::bench::addOptimizeCommand(app);
  sparring::bench::addOverheadCommand(app);
  sparring::bench::addControlCommands(app);
  sparring::bench::addNetCommands(app);
  sparring::bench::addProxyCommand(app);
  sparring::bench::addCommitmentCommand(app);
  sparring::bench::addLearningCommand(app);
  return sparring::runCommandLine(app, "sparring-bench", [&] { app.parse(argc, argv); });
}
