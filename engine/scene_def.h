#pragma once
// A scene as data: gravity, the fixed step, solver settings, ground, contact
// parameters and the characters placed in it.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/character_def.h"

namespace sparring {

struct ContactOptions {
  double friction = 0.8;    // Coulomb mu (friction pyramid approximation)
  double bounce = 0.0;      // restitution
  double erp = 0.2;         // contact error reduction
  double cfm = 1e-5;        // contact softness
  int maxPerPair = 4;       // contact points generated per touching geom pair
};

struct SolverOptions {
  // quick: ODE's iterative QuickStep (cheap, the default); exact: dWorldStep, the
  // direct LCP solver (what the locomotion paper's code used at 30 Hz).
  enum class Method { Quick, Exact } method = Method::Quick;
  int iterations = 20;      // QuickStep iterations
  double sor = 1.3;         // successive over-relaxation
  double erp = 0.2;         // joint error reduction
  double cfm = 1e-9;        // joint softness
};

struct CharacterPlacement {
  std::string name;              // "red", "blue", ...
  CharacterDef def;
  Eigen::Vector3d position{0, 0, 0};
  double yaw = 0;                // radians about +z; 0 faces +x
};

struct SceneDef {
  std::string sourceFile;
  Eigen::Vector3d gravity{0, 0, -9.81};
  double timestep = 1.0 / 60.0;  // seconds per physics step
  SolverOptions solver;
  bool ground = true;            // the plane z = 0
  ContactOptions contact;
  std::vector<CharacterPlacement> characters;

  int characterIndex(const std::string& name) const;  // -1 if absent
};

// Character asset paths inside a scene resolve relative to the scene file.
SceneDef loadScene(const std::string& path);
SceneDef parseScene(const std::string& jsonText, const std::string& sourceName, const std::string& baseDir);

// A scene holding just the given character at the origin (tests, the lab).
SceneDef singleCharacterScene(const CharacterDef& c, Eigen::Vector3d position = {0, 0, 0});

// Where the shipped assets live: $SPARRING_ASSETS, else the source tree's assets/.
std::string assetDir();
std::string assetPath(const std::string& relative);

}  // namespace sparring
