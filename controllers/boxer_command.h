#pragma once
// What a player (or the AI commander) asks of a boxer. A command can change at any tick.
#include <Eigen/Core>

namespace sparring {

enum class CommandType { Ready, MoveHand, Punch, Guard };

struct BoxerCommand {
  CommandType type = CommandType::Ready;
  int hand = 0;                          // 0: left, 1: right (MoveHand, Punch)
  Eigen::Vector3d point{0, 0, 0};        // MoveHand: world point; Punch: offset in the target bone's frame
  int targetBone = -1;                   // Punch: bone of the opponent

  static BoxerCommand ready() { return {}; }
  static BoxerCommand guard() { return {CommandType::Guard, 0, {0, 0, 0}, -1}; }
  static BoxerCommand moveHand(int hand, const Eigen::Vector3d& world) { return {CommandType::MoveHand, hand, world, -1}; }
  static BoxerCommand punch(int hand, int opponentBone, const Eigen::Vector3d& offset = {0, 0, 0}) {
    return {CommandType::Punch, hand, offset, opponentBone};
  }
};

const char* commandName(CommandType t);

// A jab (a quick upward flick of the mouse, or the drag commander's): a punch at the
// opponent's head, held this long, so that a controller that reads its command once a
// tick sees it through to the hit.
inline constexpr double kJabSeconds = 0.5;

}  // namespace sparring
