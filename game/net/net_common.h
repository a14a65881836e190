#pragma once
// What the server and the clients agree on before a match: the game version, the
// content they simulate, and how they report what happens.
#include <cstdint>
#include <functional>
#include <string>

#include "engine/scene_def.h"

namespace sparring {

// The version a peer must match exactly (protocol changes bump net::kProtocolVersion).
const char* gameVersion();

// FNV-1a of the scene file, its characters' files and the rules file: peers that
// simulate different content are refused at the handshake.
uint64_t contentHash(const SceneDef& scene, const std::string& rulesPath);

// One line of a server or client log (joins, leaves, results, problems).
using LogSink = std::function<void(const std::string&)>;
LogSink stderrLog(const std::string& prefix);

}  // namespace sparring
