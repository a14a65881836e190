#include "game/commander.h"

#include "game/ai_commander.h"
#include "game/drag_commander.h"

namespace sparring {

const char* commanderName(CommanderKind kind) { return kind == CommanderKind::Drag ? "drag" : "ai"; }

const std::map<std::string, CommanderKind>& commandersByName() {
  static const std::map<std::string, CommanderKind> names{{"ai", CommanderKind::Ai}, {"drag", CommanderKind::Drag}};
  return names;
}

std::unique_ptr<Commander> makeCommander(CommanderKind kind, int self, uint64_t seed, double difficulty) {
  if (kind == CommanderKind::Drag) return std::make_unique<DragCommander>(self, seed);
  return std::make_unique<AiCommander>(self, seed, difficulty);
}

}  // namespace sparring
