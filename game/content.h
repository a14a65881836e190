#pragma once
// What a match is played with, loaded once: the scene with its characters, the match
// rules (which own the tick rate and the damage rule), the controller settings the
// boxers plan with, and the hash peers compare at the handshake. Every binary finds
// its assets one way: --assets, else $SPARRING_ASSETS, else the source tree's assets/.
#include <cstdint>
#include <string>

#include "controllers/boxer_settings.h"
#include "engine/scene_def.h"
#include "game/match_rules.h"

namespace sparring {

// Asset files, relative to the assets folder.
struct ContentFiles {
  std::string scene = "scenes/ring.json";
  std::string rules = "rules/match.json";
  std::string controller = "controllers/boxer.json";
};

struct Content {
  std::string assets;        // the folder the files were found in
  ContentFiles files;
  SceneDef scene;
  MatchRules rules;
  ControllerOptions controller;  // for the scene's first boxer; tick rate and damage rule from the rules
  // FNV-1a of the scene file, its characters' files and the rules file (which holds
  // the tick rate): peers that would simulate differently are refused at the handshake.
  uint64_t hash = 0;
};

// Throws AssetError naming the file and field on any problem.
Content loadContent(const ContentFiles& files = {}, const std::string& assets = assetDir());

}  // namespace sparring
