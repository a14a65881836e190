#pragma once
// `sparring --view cycle.json`: the gait cycle in 3D with a follow camera.
// --strip writes 6 snapshots across one cycle side by side (for READMEs and notes).
// Keys: P or space pause, 1-5 speed (0.12x to 2x), left/right orbit, +/- zoom, Esc quits.
#include <optional>
#include <string>

#include "engine/world_state.h"
#include "net/messages.h"
#include "game/client/gl.h"

struct GLFWwindow;

namespace sparring::client {

struct ViewerOptions {
  std::string file, assets, screenshot;
  std::string strip;       // write a strip of snapshots across one cycle to this PNG and quit
  long frames = 0;         // quit after this many (0: when the window closes)
  double frameTime = 0;    // fixed seconds per frame (0: the clock)
  long reenterAt = -1;     // replays: seek to this tick and re-enter at once (scripts, tests)
};

// Returns the exit code (2: the file is broken or foreign, 1: another failure).
int runCycleViewer(GLFWwindow* window, const ViewerOptions& options);

// `sparring --view policy.json`: the trained policy acting in its env (policy_viewer.cpp).
// Keys as the cycle viewer's, and F / G push the character from the side / from behind,
// R starts a new episode. Its HUD traces the forward speed of the last ten seconds.
int runPolicyViewer(GLFWwindow* window, const ViewerOptions& options);

// `sparring --replay FILE`: a recorded match (replay_viewer.cpp). P or space pause, 1-5
// speed, , and . seek a second, Home the start, a slider any tick; E re-enters: the
// state goes to *reenter (when given) and the viewer returns, for a practice match.
}  // namespace sparring::client
namespace sparring {
struct Content;
}
namespace sparring::client {
struct ReplayReentry {
  WorldState state;
  net::MatchStatus score;
};
int runReplayViewer(GLFWwindow* window, const ViewerOptions& options, const Content& content, std::optional<ReplayReentry>* reenter);

}  // namespace sparring::client
