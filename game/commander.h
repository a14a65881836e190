#pragma once
// Who gives a boxer its commands in a headless match: the AI sparring partner (commands
// that jump now and then) or a stand-in for a person's mouse (a drag that moves the
// command every tick). Benches and bots pick one by name.
#include <map>
#include <memory>
#include <string>

#include "controllers/boxer_command.h"
#include "engine/world.h"

namespace sparring {

class Commander {
 public:
  virtual ~Commander() = default;
  // Called once per control tick with the world the boxer plans from.
  virtual BoxerCommand decide(const World& world, double tickSeconds) = 0;
};

enum class CommanderKind { Ai, Drag };
const char* commanderName(CommanderKind kind);
// Every commander by its name (ai, drag): what command lines accept.
const std::map<std::string, CommanderKind>& commandersByName();

// difficulty: the AI's (0 to 1); the drag commander has none.
std::unique_ptr<Commander> makeCommander(CommanderKind kind, int self, uint64_t seed, double difficulty);

}  // namespace sparring
