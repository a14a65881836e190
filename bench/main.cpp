// sparring-bench: headless benchmarks for the engine, the optimizers and the controller.
#include <CLI/CLI.hpp>

#include "game/apps/cli_main.h"
#include "game/apps/bench_control.h"
#include "game/apps/bench_learning.h"
#include "game/apps/bench_net.h"
#include "game/apps/bench_optimize.h"
#include "game/apps/bench_physics.h"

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
  sparring::bench::addLearningCommand(app);
  return sparring::runCommandLine(app, "sparring-bench", [&] { app.parse(argc, argv); });
}
