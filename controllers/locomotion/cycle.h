#pragma once
// One period of a gait, cut out of an FDI-MCTS run (section A3), and its file.
//
// CycleRecorder takes one frame per control step once the gait has settled and
// reports a cycle when the latest frame matches the first by the released rule: per
// end effector +1 when its root-relative position is within 0.05 m of the first
// frame's and +1 when their velocities point the same way; a cycle when the score
// reaches 2 x effectors - 1, after at least 10 frames. (Unlike the released code,
// which waits forever, a recording that grows past maxFrames starts over from the
// latest frame.)
//
// Frames store the exact world state (for Reference State Initialization) and the
// imitation targets: bone orientations and angular velocities with the root's
// heading removed, end-effector positions relative to the root in that frame and
// their smoothed velocities, and the COM relative to the first frame's COM x, y.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "engine/world.h"

namespace sparring {

struct CycleFrame {
  WorldState state;
  std::vector<Eigen::Quaterniond> boneRotation;  // heading-normalized, world frame otherwise
  std::vector<Eigen::Vector3d> boneAngularVelocity;
  std::vector<Eigen::Vector3d> effectorPosition;  // root-relative, heading-normalized
  std::vector<Eigen::Vector3d> effectorVelocity;  // m per frame, smoothed: 0.3 previous + 0.7 change
  Eigen::Vector3d com{0, 0, 0};                  // x, y relative to the first frame's COM
};

struct Cycle {
  std::string character;  // the character's name
  double rateHz = 30;     // frames per second
  int bones = 0, effectors = 0, dofs = 0;
  std::vector<CycleFrame> frames;
};

class CycleRecorder {
 public:
  CycleRecorder(const World& world, int character, int maxFrames = 150, double positionTolerance = 0.05);

  // Records the world's current state; returns true when the cycle is complete (the
  // closing frame, a repeat of the first, is not kept).
  bool add(const World& world);
  bool complete() const { return complete_; }
  const Cycle& cycle() const { return cycle_; }
  int restarts() const { return restarts_; }
  int lastScore() const { return lastScore_; }

  // The match score of two frames (per effector: position within tolerance, velocities agree).
  int score(const CycleFrame& a, const CycleFrame& b) const;
  CycleFrame frame(const World& world) const;  // with zero velocities: add() fills them

 private:
  int character_;
  int maxFrames_;
  double tolerance_;
  Cycle cycle_;
  Eigen::Vector2d origin_{0, 0};
  bool complete_ = false;
  int restarts_ = 0, lastScore_ = 0;
};

// The heading (yaw about +z) of a rotation: where its x axis points in the ground plane.
double headingOf(const Eigen::Matrix3d& rotation);

// cycle.json: {"format": "sparring-cycle", "version": 1, ...}. load() throws AssetError
// naming the file and field for a broken or foreign file; checkFits() throws when the
// cycle does not belong to the world's character (bones, DOFs, name).
void saveCycle(const Cycle& cycle, const std::string& path);
Cycle loadCycle(const std::string& path);
void checkCycleFits(const Cycle& cycle, const World& world, int character, const std::string& path);

}  // namespace sparring
