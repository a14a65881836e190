#include "game/content.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/asset_error.h"

namespace sparring {
namespace {

void mixFile(uint64_t& h, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  const std::string bytes = in ? text.str() : "missing:" + path;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
}

std::string find(const std::string& assets, const std::string& relative, const char* what) {
  const std::filesystem::path p = std::filesystem::path(assets) / relative;
  if (!std::filesystem::exists(p))
    throw AssetError(p.string(), "", std::string("no ") + what + " file here (assets folder '" + assets +
                                         "': set it with --assets or SPARRING_ASSETS)");
  return p.string();
}

}  // namespace

Content loadContent(const ContentFiles& files, const std::string& assets) {
  Content c;
  c.assets = assets;
  c.files = files;
  const std::string scenePath = find(assets, files.scene, "scene");
  const std::string rulesPath = find(assets, files.rules, "match rules");
  const std::string controllerPath = find(assets, files.controller, "controller settings");
  c.scene = loadScene(scenePath);
  if (c.scene.characters.empty()) throw AssetError(scenePath, "characters", "a match scene needs its boxers");
  c.rules = loadMatchRules(rulesPath);
  c.controller = loadControllerSettings(controllerPath, c.scene.characters[0].def);
  c.controller.tickHz = c.rules.tickHz;
  c.controller.damage = c.rules.damage;
  if (c.controller.planning.rateHz < c.rules.tickHz)
    throw AssetError(controllerPath, "planning_model.rate_hz",
                     "must be at least the tick rate of " + rulesPath + " (" + std::to_string(c.rules.tickHz) + " Hz)");
  c.hash = 14695981039346656037ull;
  mixFile(c.hash, c.scene.sourceFile);
  for (const auto& ch : c.scene.characters) mixFile(c.hash, ch.def.sourceFile);
  mixFile(c.hash, rulesPath);
  return c;
}

}  // namespace sparring
