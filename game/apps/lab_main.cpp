// sparring-lab: offline training and analysis (the movement-optimization lab).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "engine/asset_error.h"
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const sparring::AssetError& e) {
    std::fprintf(stderr, "sparring-lab: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sparring-lab: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
