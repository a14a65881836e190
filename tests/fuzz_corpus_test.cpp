// Writes the seed corpora of the fuzz targets (tests/fuzz), run by hand after a format
// changes: sparring-tests "[.corpus]". The fuzzers grow them; CTest replays them.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <random>

#include "controllers/learning/policy_file.h"
#include "controllers/llc/exploration.h"
#include "game/match_core.h"
#include "game/replay.h"
#include "net/status_query.h"
#include "net_samples.h"
#include "test_files.h"

using namespace sparring;

namespace {

void writeSeed(const std::string& target, const std::string& name, const std::vector<uint8_t>& bytes) {
  const std::filesystem::path dir = std::filesystem::path(test::testDataPath("fuzz")) / target;
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<long>(bytes.size()));
}

std::vector<uint8_t> fileBytes(const std::string& path, uint8_t prefix) {
  std::ifstream in(path, std::ios::binary);
  std::vector<uint8_t> bytes{prefix};
  bytes.insert(bytes.end(), std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return bytes;
}

std::vector<uint8_t> text(const std::string& s) { return {s.begin(), s.end()}; }

}  // namespace

TEST_CASE("write the fuzz seed corpora", "[.corpus]") {
  Content content = loadContent();
  MatchCore sim(content.scene, content.rules, Quantization::On);
  std::vector<double> swing(static_cast<size_t>(sim.world().dofCount(0)), 0.4);
  for (int t = 0; t < 5; ++t) sim.tick(swing, swing);
  int i = 0;
  for (const net::Message& m : test::sampleMessages(sim)) writeSeed("decode", "seed-" + std::to_string(i++), net::encode(m, sim.shape()));
  // More snapshots, the largest and most common message: without plans, in the countdown,
  // at the end, with a punch command and a plan far ahead.
  for (const net::Message& m : test::sampleMessages(sim)) {
    const auto* snap = std::get_if<net::Snapshot>(&m);
    if (!snap) continue;
    net::Snapshot bare = *snap;
    bare.plans[0] = bare.plans[1] = {};
    writeSeed("decode", "seed-snapshot-bare", net::encode(bare, sim.shape()));
    net::Snapshot countdown = bare;
    countdown.tick = 0;
    countdown.phase = net::Phase::Lobby;
    writeSeed("decode", "seed-snapshot-countdown", net::encode(countdown, sim.shape()));
    net::Snapshot over = *snap;
    over.phase = net::Phase::Over;
    over.status.outcome = 1;
    over.status.winner = 1;
    over.commands[0] = {2, 1, 3, {100, -200, 300}};
    over.plans[1].tick = 4000000;
    writeSeed("decode", "seed-snapshot-over", net::encode(over, sim.shape()));
  }

  writeSeed("status", "seed-query", net::encodeStatusQuery(0x01020304));
  net::ServerStatus st;
  st.name = "ring";
  st.gameVersion = "0.9";
  st.players[0] = "ann";
  writeSeed("status", "seed-answer", net::encodeStatus(st, 0x01020304));

  MatchCore core(content.scene, content.rules, Quantization::On);
  ReplayRecorder recorder;
  recorder.begin(core, content.hash, 4);
  for (int t = 0; t < 9; ++t) {
    core.tick(swing, t % 2 ? std::span<const double>() : std::span<const double>(swing));
    recorder.add(core, swing, t % 2 ? std::span<const double>() : std::span<const double>(swing));
  }
  recorder.finish(core);
  writeSeed("replay", "seed-nine-ticks", encodeReplay(recorder.replay()));

  writeSeed("ban_list", "seed-list", text("# troublemakers\n192.0.2.7\n10.0.0.1  # a comment\n\n127.0.0.1\r\n"));
  writeSeed("ban_list", "bad-list", text("10.0.0.300\n"));

  test::TempDir dir;
  writeSeed("files", "seed-cycle", fileBytes(test::testDataPath("mech-cycle.json"), 0));
  PolicyOptions pc;
  pc.hidden = {2};
  std::mt19937_64 rng(3);
  GaussianPolicy policy(3, Eigen::Vector2d(-1, -2), Eigen::Vector2d(1, 2), pc, rng);
  savePolicy(dir.file("policy.json"), "pendulum", policy, nullptr);
  writeSeed("files", "seed-policy", fileBytes(dir.file("policy.json"), 1));
  ExplorationData x;
  x.env = "hopper";
  x.method = "contact";
  x.stepSeconds = 0.01;
  x.stepsPerEpisode = 2;
  x.observationNames = {"a", "b"};
  x.jointLow = Eigen::VectorXd::Constant(1, -1);
  x.jointHigh = Eigen::VectorXd::Constant(1, 1);
  x.observations = Eigen::MatrixXd::Constant(2, 2, 0.5);
  x.next = x.observations;
  x.actions = Eigen::MatrixXd::Constant(1, 2, 0.25);
  x.parent = {-1, 0};
  saveExploration(x, dir.file("x.explore"));
  writeSeed("files", "seed-exploration", fileBytes(dir.file("x.explore"), 2));

  // The server (the first byte its setup): peer 0 and 1 connect, say Hello, answer, get
  // ready, play a little; peer 2 sends junk; peer 0 leaves and comes back. (Op bytes:
  // peer | op << 2.)
  auto op = [](int peer, int code) { return static_cast<uint8_t>(peer | code << 2); };
  std::vector<uint8_t> match = {0, op(0, 0), op(1, 0), op(0, 6), 20, op(0, 2), 0x20, op(1, 2), 0x18, op(0, 6), 20,
                                op(0, 3), 0, op(1, 3), 0, op(0, 6), 20, op(0, 4), 1, op(1, 4), 1, op(0, 6), 60,
                                op(0, 7), 0, op(1, 7), 1, op(0, 6), 30, op(2, 0), op(2, 6), 10, op(2, 5), 1, 4, 6, 1, 2, 3,
                                op(0, 1), op(0, 6), 100, op(0, 0), op(0, 2), 0x22, op(0, 6), 10, op(0, 3), 0, op(0, 6), 50};
  writeSeed("server", "seed-match", match);
  std::vector<uint8_t> crowd = {4};  // one connection a host
  for (int p = 0; p < 4; ++p)
    crowd.insert(crowd.end(), {op(p, 0), op(p, 6), 5, op(p, 2), static_cast<uint8_t>(p & 1), op(p, 6), 5, op(p, 3), 0});
  crowd.insert(crowd.end(), {op(0, 6), 100});
  writeSeed("server", "seed-crowd", crowd);
  // A private server: one wrong password, then both players with the right one play with
  // plans and commands; the ban file changes under them.
  std::vector<uint8_t> private_ = {1, op(0, 0), op(1, 0), op(2, 0), op(0, 6), 20, op(0, 2), 0x20, op(1, 2), 0x18, op(2, 2), 0x08,
                                   op(0, 6), 20, op(2, 3), 1, op(0, 3), 0, op(1, 3), 0, op(0, 6), 20, op(0, 4), 1, op(1, 4), 1,
                                   op(0, 6), 60, op(0, 8), 0, 3, 0x16, 140, op(1, 8), 1, 2, 0x0a, 100, op(0, 6), 30,
                                   op(1, 9), 0, op(0, 6), 20, op(0, 8), 0, 1, 0x11, 90, op(0, 6), 50};
  writeSeed("server", "seed-private", private_);

  // A client: the server challenges, welcomes it to the red seat, starts the match and
  // sends snapshots with plans, then ends it. (Op bytes: op | argument << 4.)
  auto cop = [](int code, int arg) { return static_cast<uint8_t>(code | arg << 4); };
  std::vector<uint8_t> client = {cop(0, 0), cop(7, 0), 10, cop(1, 1), 30, cop(7, 0), 10, cop(2, 1 | 4 | 8), cop(7, 0), 10};
  for (int t = 0; t < 6; ++t) client.insert(client.end(), {cop(3, 8), static_cast<uint8_t>(t), 0, cop(7, 0), 9});
  client.insert(client.end(), {cop(10, 0), 7, 0, 0, 0, 200, cop(7, 0), 9, cop(4, 0), cop(7, 0), 50});
  writeSeed("client", "seed-match", client);
  // One that refuses: a private server's challenge to a client without a password.
  writeSeed("client", "bad-private", {cop(11, 0), 1, 2, 3, cop(7, 0), 20, cop(1, 1), 30, cop(7, 0), 20});
}
