#pragma once
// A match as a file: what a MatchCore needs to play it again bit for bit (the opening
// state and both boxers' targets per tick), the checksum of the state after every tick
// to prove it, and a keyframe (state and score) every `keyframeEvery` ticks so a viewer
// can seek without simulating from the start.
//
// Format "SPARRING-REPLAY" version 1, little-endian (net/stream.h): a header (game and
// protocol version, content hash, quantization, shape), the opening state, the ticks,
// the keyframes, the final score, then an FNV-1a hash of every byte before it. Reading
// checks every length against the header's shape and the trailing hash, so a truncated
// or corrupted file is named as such, with the tick it breaks at where there is one.
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/world_state.h"
#include "game/content.h"
#include "net/messages.h"

namespace sparring {

class MatchCore;

// The longest replay a reader accepts (four hours at 30 Hz); the recorder stops there.
constexpr uint32_t kMaxReplayTicks = 30u * 60 * 60 * 4;

struct ReplayTick {
  std::vector<double> targets[2];  // what each boxer's targets were set to; empty: it held its targets
  uint64_t checksum = 0;           // hashState of the state after the tick
};

struct ReplayKeyframe {
  uint32_t tick = 0;  // ticks done: the state after tick `tick - 1`
  WorldState state;
  net::MatchStatus status;
};

struct Replay {
  std::string gameVersion;
  uint16_t protocol = net::kProtocolVersion;
  uint64_t contentHash = 0;
  bool quantized = false;
  uint32_t keyframeEvery = 150;
  net::Shape shape;
  int rounds = 0;            // the rules the match was played under (a server may override the content's)
  double roundSeconds = 0;
  WorldState opening;
  net::MatchStatus openingScore;  // a re-entered replay's practice match starts mid-match
  std::vector<ReplayTick> ticks;
  std::vector<ReplayKeyframe> keyframes;
  net::MatchStatus final;
  bool forfeit = false;
};

// A MatchCore at a replay's opening: its state, score and clock.
void startReplay(MatchCore& core, const Replay& replay);

// Builds a replay while a match runs: begin at its opening, add every tick after
// MatchCore::tick, finish with the match's end (the replay is whole after every add).
// Past kMaxReplayTicks it records nothing more: the replay ends there, as one saved
// mid-match does.
class ReplayRecorder {
 public:
  void begin(const MatchCore& core, uint64_t contentHash, uint32_t keyframeEvery = 150);
  void add(const MatchCore& core, std::span<const double> red, std::span<const double> blue);
  void finish(const MatchCore& core, bool forfeit = false);
  const Replay& replay() const { return replay_; }
  bool recording() const { return recording_; }

 private:
  Replay replay_;
  bool recording_ = false;
  bool full_ = false;
};

struct ReplayError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

std::vector<uint8_t> encodeReplay(const Replay& replay);
// Atomically (a temporary file beside it, then rename); never follows a symlink.
void saveReplay(const Replay& replay, const std::string& path);
// Deletes the oldest replays (match-*.replay) in `dir` until at most keepFiles of at most
// maxBytes in all remain; `spare` (the one just written) always stays. Returns what it deleted.
std::vector<std::string> pruneReplays(const std::string& dir, size_t keepFiles, uint64_t maxBytes,
                                      const std::string& spare = {});
// Throws ReplayError naming the file and the problem (not a replay, another format
// version, truncated or corrupted, at which tick).
Replay loadReplay(const std::string& path);
Replay decodeReplay(const std::vector<uint8_t>& bytes, const std::string& name);

// Re-simulates the whole replay with this content and checks every checksum and
// keyframe. `problem` is empty when it all holds; otherwise it names the first tick
// that differs, or why the replay cannot be played with this content at all.
struct ReplayVerification {
  uint32_t ticksChecked = 0;
  int keyframesChecked = 0;
  std::string problem;
  bool ok() const { return problem.empty(); }
};
ReplayVerification verifyReplay(const Replay& replay, const Content& content);
// Why this content cannot play the replay (other content, another build, another
// scene's shape); empty when it can.
std::string replayIncompatibility(const Replay& replay, const Content& content);
// The content's rules with the replay's rounds and round length.
MatchRules replayRules(const Replay& replay, const MatchRules& contentRules);

}  // namespace sparring
