#pragma once
// A character as data: bones (rigid bodies), joints (with per-DOF limits, torque and
// gain), end effectors, the ready pose and self-collision rules. Loaded from JSON
// (format documented in assets/README.md); angles are radians in memory, degrees on disk.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace sparring {

enum class ShapeType { Capsule, Box, Sphere };
enum class JointType { Ball, Hinge, Universal, Fixed };

struct ShapeDef {
  ShapeType type = ShapeType::Sphere;
  double radius = 0;               // capsule, sphere
  double length = 0;               // capsule: cylinder length along the bone's local z
  Eigen::Vector3d size{0, 0, 0};   // box: full edge lengths
};

struct BoneDef {
  std::string name;
  ShapeDef shape;
  double mass = 0;
  Eigen::Vector3d position{0, 0, 0};                        // rest pose, character frame
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

struct DofDef {
  double lo = 0, hi = 0;   // radians
  double maxTorque = 0;    // N m (motor force limit)
};

struct JointDef {
  std::string name;
  JointType type = JointType::Fixed;
  int parent = -1, child = -1;         // bone indices
  Eigen::Vector3d anchor{0, 0, 0};      // rest pose, character frame
  // Rest-pose axes in the character frame. Ball: 3 orthonormal axes (flex, abduct,
  // twist order of the intrinsic Euler decomposition); hinge: 1; universal: 2.
  std::vector<Eigen::Vector3d> axes;
  std::vector<DofDef> dofs;
  double gain = 0;                     // P-controller: motor speed = gain * (target - angle)
  double maxSpeed = 12;                // rad/s: the P-controller's speed command is clamped to this
};

struct EffectorDef {
  std::string name;
  int bone = -1;
  Eigen::Vector3d offset{0, 0, 0};  // in the bone's local frame
};

// What gait optimization needs to know about a character (optional "locomotion" block):
// which effectors are feet (balance is measured over them), which bones must never
// touch the ground (a fall), and how far each bone's orientation may stray (the pose
// cost's tolerance).
struct LocomotionDef {
  bool present = false;
  std::vector<int> feet;              // effector indices
  std::vector<int> fallBones;         // bone indices
  std::vector<double> angleTolerance; // per bone, radians
};

struct CharacterDef {
  std::string name;
  std::string sourceFile;
  int rootBone = 0;
  bool rootAnchored = false;       // root fixed to the world (kinematic) or free
  // Planar (the lab's 2D benchmark characters): the root moves only in the character's
  // x-z plane and turns only about its y axis; with hinges about y the whole body stays
  // in that plane.
  bool rootPlanar = false;
  std::vector<BoneDef> bones;
  std::vector<JointDef> joints;
  std::vector<EffectorDef> effectors;
  std::vector<double> readyPose;   // one target angle per DOF, radians
  LocomotionDef locomotion;
  // selfCollide[a * bones.size() + b]: do bones a and b of this character collide?
  std::vector<bool> selfCollide;

  int dofCount() const;
  std::vector<std::string> dofNames() const;  // "joint.0", "elbow_l", ...
  int boneIndex(const std::string& name) const;      // -1 if absent
  int effectorIndex(const std::string& name) const;  // -1 if absent
  int jointIndex(const std::string& name) const;     // -1 if absent
  int firstDofOfJoint(int joint) const;
  bool bonesCollide(int a, int b) const { return selfCollide[a * bones.size() + b]; }
  double totalMass() const;
};

int dofCountOf(JointType type);

// Throws AssetError on any problem.
CharacterDef loadCharacter(const std::string& path);
CharacterDef parseCharacter(const std::string& jsonText, const std::string& sourceName);

}  // namespace sparring
