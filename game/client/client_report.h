#pragma once
// `sparring --report FILE`: the match state at exit as JSON, for scripts and tests. Its
// keys are an interface (tests/client_*_test.py read them). No GL here.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "game/client/net_session.h"
#include "game/client/practice_session.h"
#include "net/status_query.h"

namespace sparring::client {

struct ClientRun {
  long frames = 0;
  double medianFrameSeconds = 0, wallSeconds = 0;
  std::vector<long> hitFrames;      // frames where a landed punch's effects began
  std::string sound;                // on, muted or none
  std::vector<net::FoundServer> lanServers;
};

// `active`: the session the human commanded last (the networked one, if any); `net`:
// the networked match's view, if one is open.
nlohmann::json clientReport(const ClientRun& run, const PracticeSession& practice, const ClientSession& active,
                            const NetSession::View* net);

// Writes it; false (and a message on stderr) if the file cannot be written.
bool writeClientReport(const std::string& path, const nlohmann::json& report);

}  // namespace sparring::client
