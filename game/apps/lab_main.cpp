// sparring-lab: offline training and analysis (the movement-optimization lab).
#include <CLI/CLI.hpp>

#include "game/apps/cli_main.h"
#include "game/apps/lab_tools.h"
#include "game/apps/lab_train.h"

int main(int argc, char** argv) {
  CLI::App app{"sparring-lab: train and analyse neural policies on Sparring's engine (PPO, PPO-CMA)"};
  app.require_subcommand(1);
  static std::string assets = SPARRING_SOURCE_DIR "/assets";
  app.add_option("--assets", assets, "Assets directory")->capture_default_str();
  sparring::lab::addTrainCommand(app, assets);
  sparring::lab::addGridCommand(app, assets);
  sparring::lab::addRolloutCommand(app, assets);
  sparring::lab::addPlotCommand(app);
  return sparring::runCommandLine(app, "sparring-lab", [&] { app.parse(argc, argv); });
}
