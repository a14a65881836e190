#pragma once
// Small hand-made characters and scenes for engine tests.
#include <nlohmann/json.hpp>
#include <string>

#include "engine/character_def.h"
#include "engine/scene_def.h"

namespace sparring::test {

// A free sphere (one bone, no joints).
inline CharacterDef sphereCharacter(double radius = 0.1, double mass = 2.0) {
  nlohmann::json j = {{"format", "sparring-character"}, {"version", 1}, {"name", "ball"},
                      {"root", {{"bone", "ball"}, {"anchored", false}}},
                      {"bones", {{{"name", "ball"}, {"shape", {{"type", "sphere"}, {"radius", radius}}},
                                  {"mass", mass}, {"position", {0, 0, 0}}}}},
                      {"joints", nlohmann::json::array()}};
  return parseCharacter(j.dump(), "sphere (test)");
}

// Three capsules hanging in a chain from an anchored root, joined by hinges; the
// tip is bent back so that it overlaps the root when the joints fold.
inline CharacterDef foldingChain(bool selfCollide) {
  auto capsule = [](const char* name, double z) {
    return nlohmann::json{{"name", name}, {"shape", {{"type", "capsule"}, {"radius", 0.05}, {"length", 0.3}}},
                          {"mass", 1.0}, {"position", {0, 0, z}}};
  };
  auto hinge = [](const char* name, const char* parent, const char* child, double z) {
    return nlohmann::json{{"name", name}, {"type", "hinge"}, {"parent", parent}, {"child", child},
                          {"anchor", {0, 0, z}}, {"axes", {{0, 1, 0}}}, {"limits_deg", {{-170, 170}}},
                          {"max_torque", 50}, {"gain", 10}};
  };
  nlohmann::json j = {{"format", "sparring-character"}, {"version", 1}, {"name", "chain"},
                      {"root", {{"bone", "a"}, {"anchored", true}}},
                      {"bones", {capsule("a", 1.8), capsule("b", 1.4), capsule("c", 1.0)}},
                      {"joints", {hinge("ab", "a", "b", 1.6), hinge("bc", "b", "c", 1.2)}},
                      {"ready_pose_deg", {{"ab", {0}}, {"bc", {0}}}},
                      {"self_collision", {{"default", selfCollide}}}};
  return parseCharacter(j.dump(), "chain (test)");
}

inline SceneDef ringScene() { return loadScene(assetPath("scenes/ring.json")); }

}  // namespace sparring::test
