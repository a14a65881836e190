#include "game/drag_commander.h"

#include <Eigen/Geometry>
#include <algorithm>

#include "controllers/boxer_tasks.h"

namespace sparring {

namespace {
constexpr double kTurnSeconds = 0.12;    // how quickly the cursor's velocity follows a new heading
constexpr double kArrivalMeters = 0.05;  // a waypoint this close is reached: the next one is drawn
constexpr double kJabReach = 1.1;        // m from the own torso to the opponent's head (the AI's reach)
}  // namespace

DragCommander::DragCommander(int self, uint64_t seed) : self_(self), opponent_(1 - self), rng_(seed) {}

Eigen::Vector3d DragCommander::waypoint(const World& world) {
  const auto& placed = world.def().characters[self_];
  const Eigen::Vector3d local = drawReachTarget(placed.def, hand_, [this] { return uniform(0, 1); });
  return placed.position + Eigen::AngleAxisd(placed.yaw, Eigen::Vector3d::UnitZ()) * local;
}

void DragCommander::startDrag(const World& world) {
  phase_ = Phase::Drag;
  hand_ = uniform(0, 1) < 0.5 ? 0 : 1;
  // The button goes down where the hand is: the drag starts from it.
  cursor_ = world.effectorPosition(self_, world.character(self_).effectorIndex(hand_ == 0 ? "hand_l" : "hand_r"));
  velocity_.setZero();
  waypoint_ = waypoint(world);
  speed_ = uniform(kMinSpeed, kMaxSpeed);
  retargetLeft_ = uniform(kMinRetarget, kMaxRetarget);
  phaseLeft_ = uniform(1.0, 4.0);
}

void DragCommander::endDrag(const World& world) {
  const CharacterDef& me = world.character(self_);
  const Eigen::Vector3d torso = world.bonePosition(self_, me.boneIndex("torso"));
  const int head = world.character(opponent_).boneIndex("head");
  if ((world.bonePosition(opponent_, head) - torso).norm() < kJabReach && uniform(0, 1) < 0.6) {
    phase_ = Phase::Jab;  // a flick up at the end of the drag
    phaseLeft_ = kJabSeconds;
    command_ = BoxerCommand::punch(hand_, head);
  } else {
    phase_ = Phase::Pause;  // the button let go
    phaseLeft_ = uniform(0.1, 0.5);
    command_ = BoxerCommand::ready();
  }
}

BoxerCommand DragCommander::decide(const World& world, double dt) {
  phaseLeft_ -= dt;
  switch (phase_) {
    case Phase::Pause:
      if (phaseLeft_ <= 0) startDrag(world);
      break;
    case Phase::Jab:
      if (phaseLeft_ <= 0) {
        phase_ = Phase::Pause;
        phaseLeft_ = uniform(0.1, 0.3);
        command_ = BoxerCommand::ready();
      }
      return command_;
    case Phase::Drag:
      if (phaseLeft_ <= 0) {
        endDrag(world);
        return command_;
      }
      break;
  }
  if (phase_ != Phase::Drag) return command_;
  retargetLeft_ -= dt;
  if (retargetLeft_ <= 0 || (waypoint_ - cursor_).norm() < kArrivalMeters) {
    waypoint_ = waypoint(world);
    speed_ = uniform(kMinSpeed, kMaxSpeed);
    retargetLeft_ = uniform(kMinRetarget, kMaxRetarget);
  }
  // The velocity turns smoothly toward the waypoint and slows on arrival; it never
  // exceeds the drag's speed.
  const Eigen::Vector3d toGo = waypoint_ - cursor_;
  const double distance = toGo.norm();
  Eigen::Vector3d wanted = Eigen::Vector3d::Zero();
  if (distance > 1e-9) wanted = toGo / distance * std::min(speed_, distance / kTurnSeconds);
  velocity_ += (wanted - velocity_) * std::min(1.0, dt / kTurnSeconds);
  if (velocity_.norm() > speed_) velocity_ *= speed_ / velocity_.norm();
  cursor_ += velocity_ * dt;
  command_ = BoxerCommand::moveHand(hand_, cursor_);
  return command_;
}

}  // namespace sparring
