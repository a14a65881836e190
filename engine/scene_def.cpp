#include "engine/scene_def.h"

#include <cstdlib>
#include <filesystem>
#include <numbers>

#include "engine/json_fields.h"

namespace sparring {

int SceneDef::characterIndex(const std::string& name) const {
  for (size_t i = 0; i < characters.size(); ++i)
    if (characters[i].name == name) return static_cast<int>(i);
  return -1;
}

SceneDef parseScene(const std::string& text, const std::string& source, const std::string& baseDir) {
  nlohmann::json json = JsonField::parseDocument(text, source);
  JsonField doc(json, source, "");
  doc.requireFormat("sparring-scene");
  doc.allowOnlyKeys({"format", "version", "description", "gravity", "rate_hz", "solver", "ground", "contact",
                     "characters"});

  SceneDef s;
  s.sourceFile = source;
  if (auto g = doc.optional("gravity")) s.gravity = g->vec3();
  if (auto r = doc.optional("rate_hz")) {
    double hz = r->positiveNumber();
    if (hz < 10 || hz > 2000) r->fail("physics rate must be between 10 and 2000 Hz");
    s.timestep = 1.0 / hz;
  }
  if (auto f = doc.optional("solver")) {
    f->allowOnlyKeys({"method", "iterations", "sor", "erp", "cfm"});
    if (auto m = f->optional("method")) {
      const std::string name = m->string();
      if (name == "quick") s.solver.method = SolverOptions::Method::Quick;
      else if (name == "exact") s.solver.method = SolverOptions::Method::Exact;
      else m->fail("unknown solver method '" + name + "' (expected quick or exact)");
    }
    s.solver.iterations = f->integer("iterations", s.solver.iterations);
    if (s.solver.iterations < 1 || s.solver.iterations > 500) (*f)["iterations"].fail("must be between 1 and 500");
    s.solver.sor = f->positiveNumber("sor", s.solver.sor);
    s.solver.erp = f->positiveNumber("erp", s.solver.erp);
    s.solver.cfm = f->positiveNumber("cfm", s.solver.cfm);
  }
  s.ground = doc.boolean("ground", true);
  if (auto f = doc.optional("contact")) {
    f->allowOnlyKeys({"friction", "bounce", "erp", "cfm", "max_per_pair"});
    s.contact.friction = f->optional("friction") ? (*f)["friction"].nonNegativeNumber() : s.contact.friction;
    s.contact.bounce = f->optional("bounce") ? (*f)["bounce"].nonNegativeNumber() : s.contact.bounce;
    s.contact.erp = f->positiveNumber("erp", s.contact.erp);
    s.contact.cfm = f->positiveNumber("cfm", s.contact.cfm);
    s.contact.maxPerPair = f->integer("max_per_pair", s.contact.maxPerPair);
    if (s.contact.maxPerPair < 1 || s.contact.maxPerPair > 16) (*f)["max_per_pair"].fail("must be between 1 and 16");
  }
  for (auto& cf : doc["characters"].elements(1)) {
    cf.allowOnlyKeys({"name", "asset", "position", "yaw_deg"});
    CharacterPlacement p;
    p.name = cf["name"].string();
    if (s.characterIndex(p.name) >= 0) cf["name"].fail("duplicate character name '" + p.name + "'");
    std::string asset = cf["asset"].string();
    std::filesystem::path assetPath = std::filesystem::path(baseDir) / asset;
    if (!std::filesystem::exists(assetPath)) cf["asset"].fail("character file not found: " + assetPath.string());
    p.def = loadCharacter(assetPath.string());
    if (auto pos = cf.optional("position")) p.position = pos->vec3();
    p.yaw = cf.number("yaw_deg", 0.0) * std::numbers::pi / 180.0;
    s.characters.push_back(std::move(p));
  }
  return s;
}

SceneDef loadScene(const std::string& path) {
  std::string dir = std::filesystem::path(path).parent_path().string();
  return parseScene(JsonField::readFile(path), path, dir.empty() ? "." : dir);
}

SceneDef singleCharacterScene(const CharacterDef& c, Eigen::Vector3d position) {
  SceneDef s;
  s.sourceFile = "(built-in single-character scene)";
  s.characters.push_back({c.name, c, position, 0.0});
  return s;
}

std::string assetDir() {
  if (const char* env = std::getenv("SPARRING_ASSETS"); env && *env) return env;
  return SPARRING_ASSET_DIR;
}

std::string assetPath(const std::string& relative) { return (std::filesystem::path(assetDir()) / relative).string(); }

}  // namespace sparring
