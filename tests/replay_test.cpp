// Replays: a recorded match re-simulates to the same checksums, and a broken file is
// named as truncated, corrupted or foreign, with the tick where there is one.
#include <catch2/catch.hpp>
#include <cmath>

#include "game/match_core.h"
#include "game/replay.h"
#include "test_files.h"

using namespace sparring;

namespace {

// A match whose boxers swing their joints between the limits: contacts, no controller.
Replay recordSwings(const Content& content, Quantization q, int ticks, uint32_t keyframeEvery = 20) {
  MatchCore core(content.scene, content.rules, q);
  ReplayRecorder recorder;
  recorder.begin(core, content.hash, keyframeEvery);
  std::vector<double> targets[2];
  for (int c = 0; c < 2; ++c) targets[c].resize(static_cast<size_t>(core.world().dofCount(c)));
  for (int t = 0; t < ticks; ++t) {
    for (int c = 0; c < 2; ++c)
      for (size_t d = 0; d < targets[c].size(); ++d) targets[c][d] = 1.2 * std::sin(0.2 * t + 0.7 * d + c);
    core.tick(targets[0], t % 3 == 0 ? std::span<const double>() : std::span<const double>(targets[1]));  // blue sometimes holds
    recorder.add(core, targets[0], t % 3 == 0 ? std::span<const double>() : std::span<const double>(targets[1]));
  }
  recorder.finish(core);
  return recorder.replay();
}

}  // namespace

TEST_CASE("a recorded match round-trips through its file and re-simulates to every checksum", "[replay]") {
  const Content content = loadContent();
  for (const Quantization q : {Quantization::Off, Quantization::On}) {
    const Replay r = recordSwings(content, q, 70);
    REQUIRE(r.ticks.size() == 70);
    CHECK(r.keyframes.size() == 3);  // ticks 20, 40, 60
    const test::TempDir dir;
    const std::string file = dir.file("match.replay");
    saveReplay(r, file);
    const Replay back = loadReplay(file);
    CHECK(back.ticks.size() == 70);
    CHECK(back.ticks[5].targets[1] == r.ticks[5].targets[1]);
    CHECK(back.ticks[6].targets[1].empty());  // blue held its targets
    CHECK(back.quantized == (q == Quantization::On));
    CHECK(hashState(back.opening) == hashState(r.opening));
    const ReplayVerification v = verifyReplay(back, content);
    INFO(v.problem);
    CHECK(v.ok());
    CHECK(v.ticksChecked == 70);
    CHECK(v.keyframesChecked == 3);
    // An input changed after the fact is caught at its tick.
    Replay edited = back;
    edited.ticks[33].targets[0][2] = 0.25 - edited.ticks[33].targets[0][2] / 4;  // within the limits, elsewhere
    const ReplayVerification bad = verifyReplay(edited, content);
    CHECK_THAT(bad.problem, Catch::Contains("after tick 33 differs"));
    CHECK(bad.ticksChecked == 33);
  }
}

TEST_CASE("a truncated, corrupted, foreign or other-version replay gets a clear error", "[replay]") {
  const Content content = loadContent();
  const Replay r = recordSwings(content, Quantization::Off, 30);
  const std::vector<uint8_t> bytes = encodeReplay(r);
  // Truncated in the middle of the ticks.
  std::vector<uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<long>(bytes.size() / 2));
  CHECK_THROWS_WITH(decodeReplay(cut, "m.replay"), Catch::Contains("m.replay: truncated or corrupted at tick"));
  CHECK_THROWS_WITH(decodeReplay({}, "m.replay"), Catch::Contains("not a Sparring replay"));
  // One flipped bit in a checksum: every length still fits, the trailing hash does not.
  std::vector<uint8_t> flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x10;
  CHECK_THROWS_WITH(decodeReplay(flipped, "m.replay"), Catch::Contains("corrupted"));
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  CHECK_THROWS_AS(decodeReplay(longer, "m.replay"), ReplayError);
  std::vector<uint8_t> future = bytes;
  future[15] = 9;  // the format version follows the 15-byte magic
  CHECK_THROWS_WITH(decodeReplay(future, "m.replay"), Catch::Contains("replay format version 9"));
  CHECK_THROWS_WITH(loadReplay("/nonexistent/m.replay"), Catch::Contains("cannot open"));
  // Other content or another build: refused before simulating.
  Replay foreign = r;
  foreign.contentHash ^= 1;
  CHECK_THAT(verifyReplay(foreign, content).problem, Catch::Contains("recorded with other content"));
  Replay older = r;
  older.gameVersion = "0.0.1";
  CHECK_THAT(verifyReplay(older, content).problem, Catch::Contains("recorded by Sparring 0.0.1"));
}

#include "game/net/net_match_runner.h"
#include "net_test_support.h"

TEST_CASE("a server writes each match's replay and it verifies against the match it played", "[replay][netsim]") {
  const test::TempDir dir;
  NetMatchSetup setup;
  setup.transport = NetMatchSetup::Transport::Simulated;
  setup.evaluations = 4, setup.population = 4, setup.roundSeconds = 3, setup.seed = 7;
  setup.replayDir = dir.file("replays");
  const NetMatchReport r = runNetMatch(setup, test::kQuiet);
  REQUIRE(r.completed);
  REQUIRE(r.replays.size() == 1);
  const Replay replay = loadReplay(r.replays[0]);
  CHECK(replay.quantized);
  REQUIRE(replay.ticks.size() == r.applied.size());
  for (size_t t = 0; t < replay.ticks.size(); ++t) CHECK(replay.ticks[t].checksum == r.applied[t].checksum);
  CHECK(replay.final.health[0] == r.result.health[0]);
  const ReplayVerification v = verifyReplay(replay, loadContent());
  INFO(v.problem);
  CHECK(v.ok());
  CHECK(v.ticksChecked == r.result.ticks);
}
