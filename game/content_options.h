#pragma once
// The content flags every binary shares: where the assets are and which scene, rules
// and controller settings to play with (paths relative to the assets folder).
#include <CLI/CLI.hpp>

#include "cli/shared_options.h"
#include "game/content.h"

namespace sparring {

struct ContentOptions {
  std::string assets = assetDir();
  ContentFiles files;
  Content load() const { return loadContent(files, assets); }
};

inline void addContentOptions(CLI::App& app, ContentOptions& o) {
  cli::addAssets(app, o.assets);
  app.add_option("--scene", o.files.scene, "Scene, relative to the assets folder")->capture_default_str();
  app.add_option("--rules", o.files.rules, "Match rules (tick rate, damage, rounds)")->capture_default_str();
  app.add_option("--settings", o.files.controller, "Controller settings")->capture_default_str();
}

}  // namespace sparring
