#pragma once
// What the server and the clients agree on before a match: the game version (the
// content's hash is in game/content.h), and how they report what happens.
#include <cstdint>
#include <functional>
#include <string>

#include "engine/scene_def.h"

namespace sparring {

// The version a peer must match exactly (protocol changes bump net::kProtocolVersion).
const char* gameVersion();

// One line of a server or client log (joins, leaves, results, problems).
using LogSink = std::function<void(const std::string&)>;
LogSink stderrLog(const std::string& prefix);

}  // namespace sparring
