// Replays: a recorded match re-simulates to the same checksums, and a broken file is
// named as truncated, corrupted or foreign, with the tick where there is one.
#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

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

TEST_CASE("a replay's counts are checked against its bytes, and its keyframes against its checksums", "[replay]") {
  const Content content = loadContent();
  const Replay r = recordSwings(content, Quantization::Off, 30, 10);
  const std::vector<uint8_t> bytes = encodeReplay(r);
  // Where the tick count sits: the first byte where an empty replay's encoding differs.
  Replay empty = r;
  empty.ticks.clear();
  empty.keyframes.clear();
  const std::vector<uint8_t> none = encodeReplay(empty);
  size_t at = 0;
  while (at < none.size() && none[at] == bytes[at]) ++at;
  REQUIRE(bytes[at] == 30);
  // 400,000 ticks claimed by a file of a few kilobytes: refused before allocating them.
  std::vector<uint8_t> inflated = bytes;
  const uint32_t claimed = 400000;
  for (int i = 0; i < 4; ++i) inflated[at + i] = static_cast<uint8_t>(claimed >> (8 * i));
  CHECK_THROWS_WITH(decodeReplay(inflated, "m.replay"), Catch::Contains("the header counts 400000 ticks"));
  // A keyframe that is not the recorded state (the file's own hash made to match): a
  // seek would restore it as it is.
  Replay forged = r;
  REQUIRE(forged.keyframes.size() >= 2);
  forged.keyframes[1].state.bodies[0].position[2] += 0.5;
  CHECK_THROWS_WITH(decodeReplay(encodeReplay(forged), "m.replay"), Catch::Contains("keyframe 1") && Catch::Contains("not the state recorded"));
  Replay shuffled = r;
  std::swap(shuffled.keyframes[0], shuffled.keyframes[1]);
  CHECK_THROWS_WITH(decodeReplay(encodeReplay(shuffled), "m.replay"), Catch::Contains("out of order"));
  CHECK_NOTHROW(decodeReplay(bytes, "m.replay"));
}

TEST_CASE("saving a replay never follows a symlink, and old replays are pruned by count and bytes", "[replay]") {
  test::TempDir dir;
  const Content content = loadContent();
  const Replay r = recordSwings(content, Quantization::Off, 10);
  // A planted link where the temporary file goes used to be written through.
  const std::string victim = dir.file("victim");
  { std::ofstream(victim) << "keep me"; }
  const std::string path = dir.file("match-1.replay");
  std::filesystem::create_symlink(victim, path + ".partial");
  saveReplay(r, path);
  std::ifstream in(victim);
  std::string text;
  std::getline(in, text);
  CHECK(text == "keep me");
  CHECK_NOTHROW(loadReplay(path));
  CHECK_FALSE(std::filesystem::exists(path + ".partial"));
  // Retention: the newest stay.
  const auto size = std::filesystem::file_size(path);
  for (int i = 2; i <= 6; ++i) {
    saveReplay(r, dir.file("match-" + std::to_string(i) + ".replay"));
    std::filesystem::last_write_time(dir.file("match-" + std::to_string(i) + ".replay"),
                                     std::filesystem::last_write_time(path) + std::chrono::seconds(i));
  }
  std::ofstream(dir.file("notes.txt")) << "not a replay";
  auto removed = pruneReplays(dir.path().string(), 4, 1ull << 40, dir.file("match-6.replay"));
  CHECK(removed.size() == 2);
  CHECK_FALSE(std::filesystem::exists(path));
  CHECK_FALSE(std::filesystem::exists(dir.file("match-2.replay")));
  CHECK(std::filesystem::exists(dir.file("match-3.replay")));
  CHECK(std::filesystem::exists(dir.file("notes.txt")));
  removed = pruneReplays(dir.path().string(), 100, 2 * size, dir.file("match-6.replay"));
  CHECK(removed.size() == 2);  // two files' bytes: match-5 and match-6 stay
  CHECK(std::filesystem::exists(dir.file("match-5.replay")));
  CHECK(std::filesystem::exists(dir.file("match-6.replay")));
}

#include "game/net/net_match_runner.h"
#include "net_test_support.h"

TEST_CASE("a server writes each match's replay and it verifies against the match it played", "[replay][netsim]") {
  const test::TempDir dir;
  NetMatchOptions setup;
  setup.transport = NetMatchOptions::Transport::Simulated;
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

TEST_CASE("a replay's opening and keyframe states are checked before the physics sees them", "[replay]") {
  const Content content = loadContent();
  const Replay r = recordSwings(content, Quantization::Off, 30, 10);
  Replay bent = r;
  bent.opening.bodies[2].quaternion[0] *= 1.5;  // not a rotation
  CHECK_THROWS_WITH(decodeReplay(encodeReplay(bent), "m.replay"),
                    Catch::Contains("opening state cannot be played") && Catch::Contains("body 2 has a quaternion of length"));
  Replay far = r;
  far.keyframes[1].state.bodies[0].position[0] = 1e300;
  CHECK_THROWS_WITH(decodeReplay(encodeReplay(far), "m.replay"), Catch::Contains("keyframe 1 cannot be played") && Catch::Contains("beyond 1000"));
}

TEST_CASE("the recorder stops at the longest replay a reader accepts", "[replay]") {
  const Content content = loadContent();
  MatchCore core(content.scene, content.rules, Quantization::Off);
  ReplayRecorder recorder;
  recorder.begin(core, content.hash, 1000000);
  core.tick({}, {});  // tick 1: no keyframe falls due below a million
  for (uint32_t t = 0; t < kMaxReplayTicks + 5; ++t) recorder.add(core, {}, {});  // the same state: only the count matters
  recorder.finish(core);
  CHECK(recorder.replay().ticks.size() == kMaxReplayTicks);
}
