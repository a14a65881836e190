#pragma once
// The client's screens (screen.h). A factory throws ScreenError when its file cannot be
// shown; the message names the file and the problem.
#include <memory>
#include <stdexcept>
#include <string>

#include "game/client/match_context.h"
#include "game/client/screen.h"

namespace sparring::client {

struct ScreenError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The match screens, over the shared MatchContext.
std::unique_ptr<Screen> makeMenuScreen(MatchContext& match, Navigator& nav, const std::string& problem);
std::unique_ptr<Screen> makePracticeScreen(MatchContext& match, Navigator& nav);
// Host, join or (params.spectate) watch. Throws std::exception when the match cannot start.
std::unique_ptr<Screen> makeNetworkScreen(MatchContext& match, Navigator& nav, const NetSessionOptions& params);

// The viewers, each on its own scene. `reenterAt` >= 0: at once from that tick to practice.
std::unique_ptr<Screen> makeReplayScreen(const std::string& file, const Content& content, Navigator& nav, long reenterAt);
std::unique_ptr<Screen> makeCycleScreen(const std::string& file, const std::string& assets, Navigator& nav);
std::unique_ptr<Screen> makePolicyScreen(const std::string& file, const std::string& assets, Navigator& nav);
// --strip: six snapshots across the cycle, side by side, into a PNG. Returns the exit code.
int writeCycleStrip(const std::string& file, const std::string& assets, const std::string& png, int width, int height);

}  // namespace sparring::client
