#pragma once
// What "walk forward at 1 m/s" means to the gait optimizer (FDI-MCTS, Publication II,
// as released): the cost of one step of a character's state, falls, and the state
// vector that the planner's nearest-neighbour search and its actor network read.
//
// Cost per step (released code, OdeSimpleWalker): per bone (angle to its rest
// orientation turned toward the walking direction / its tolerance)^2, + |COM - feet|^2
// / 0.025^2 (feet: mean x, y of the feet, z of the highest; z counts only when the COM
// is below it), + |v_COM - 1 m/s x direction|^2 / 0.05^2 (upward deviation ignored),
// + sum over joints |torque|^2 / 80^2.
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "engine/world.h"

namespace sparring {

struct GaitGoal {
  Eigen::Vector3d direction{1, 0, 0};  // walking direction (horizontal, unit); the character frame's forward
  double speed = 1.0;                  // m/s
  double velocityTolerance = 0.05;     // m/s
  double balanceTolerance = 0.025;     // m
  double torqueScale = 80;             // N m
  double brokenJump = 0.25;            // m: a COM jump this large in one step means the physics blew up
};

class GaitTask {
 public:
  // Throws std::invalid_argument when the character has no locomotion block (feet,
  // fall bones) or no end effectors.
  GaitTask(const World& world, int character, GaitGoal goal = {});

  int character() const { return character_; }
  const GaitGoal& goal() const { return goal_; }

  struct StepCost {
    double pose = 0, balance = 0, velocity = 0, torque = 0;
    double total() const { return pose + balance + velocity + torque; }
  };
  StepCost stepCost(const World& world) const;  // of the state after a step
  // A fall bone touched the ground during the last step.
  bool fallen(const World& world) const;
  // The COM moved implausibly far in the last step (compare with the COM before it).
  bool broken(const Eigen::Vector3d& comBefore, const World& world) const;

  // [root height, root quaternion (w,x,y,z) and every bone's angular velocity in the
  // walking frame, every DOF angle, one spare slot] (section A1: 87/69/37 values for
  // wolf/orc/mech; no linear velocities, as released).
  int stateSize() const { return stateSize_; }
  void state(const World& world, std::span<double> out) const;

  double forwardSpeed(const World& world) const;  // COM velocity along the direction
  double forwardPosition(const World& world) const;

 private:
  int character_;
  GaitGoal goal_;
  Eigen::Quaterniond walkFrame_;                 // rotation from the character frame to the walking frame
  std::vector<Eigen::Quaterniond> restRotation_; // per bone, world frame at rest, turned to the direction
  std::vector<double> tolerance_;
  std::vector<int> feet_;                        // effector indices
  std::vector<char> fallBone_;
  int stateSize_ = 0;
};

}  // namespace sparring
