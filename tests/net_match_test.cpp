// Networked matches: end to end over real UDP on loopback (a clean link and a lossy
// proxy), and the game logic over the in-process simulated network in virtual time
// (impaired links, handshake refusals, spectators, reconnects, forfeits, the end of a
// server's last match, giving up on an absent server): fast and deterministic.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "controllers/boxer_settings.h"
#include "game/net/net_match_runner.h"
#include "game/stats.h"
#include "net/enet_host.h"
#include "net_test_support.h"

using namespace sparring;

namespace {

using test::kQuiet;
using test::now;

// Small budgets and half speed, so that the bots keep up even in a sanitizer build.
NetMatchSetup shortMatch(const std::string& link) {
  NetMatchSetup s;
  s.link = net::linkProfile(link);
  s.evaluations = 4;
  s.population = 4;  // the least CMA-ES takes: these tests are about the network, not the planning
  s.speed = 0.5;
  s.roundSeconds = 5;
  s.rounds = 1;
  s.seed = 3;
  return s;
}

// What every networked match must satisfy, whatever the link did. How many ticks carry
// a player's own action is a property of the link alone only in virtual time: on the
// wall clock it also measures how fast this machine plans (a loaded sanitizer build
// on CI planned 60 of 150 in time), so there the test asks only that actions arrive.
void checkMatch(const NetMatchSetup& setup, const NetMatchReport& r) {
  const bool virtualTime = setup.transport == NetMatchSetup::Transport::Simulated;
  INFO("link " << setup.link.name << ": " << r.failure);
  REQUIRE(r.completed);
  // The round runs its 150 ticks unless a knock-out ends it sooner.
  const bool knockout = r.result.outcome == MatchOutcome::KnockOut;
  INFO("ticks " << r.result.ticks << (knockout ? ", knock-out" : ""));
  if (knockout) CHECK(r.result.ticks < 150);
  else CHECK(r.result.ticks == 150);
  // Every action the server applied as a player's own is exactly what that player
  // sent for that very tick: nothing applied twice, late or out of order.
  long own[2] = {0, 0};
  for (const AppliedTick& a : r.applied)
    for (int c = 0; c < 2; ++c) {
      if (!a.own[c]) continue;
      ++own[c];
      auto it = r.sent[c].find(a.tick);
      REQUIRE(it != r.sent[c].end());
      CHECK(it->second == a.targets[c]);
    }
  CHECK(r.server.inputsConflicting == 0);
  // Clients converged: they hold the server's state, checked by checksum each snapshot.
  for (int c = 0; c < 2; ++c) {
    CHECK(r.players[c].divergences == 0);
    CHECK(r.players[c].snapshots > static_cast<long>(r.result.ticks) / 3);
    const uint32_t k = r.lastSnapshotTick[c];
    REQUIRE(k >= 1);
    REQUIRE(k <= r.applied.size());
    CHECK(r.lastSnapshotChecksum[c] == r.applied[k - 1].checksum);
    // Every tick had the player's own action or was counted as missing.
    CHECK(own[c] + r.server.missingInputs[c] == static_cast<long>(r.applied.size()));
    if (virtualTime) CHECK(own[c] > static_cast<long>(r.result.ticks) * 2 / 3);  // most ticks had the player's own action
    else CHECK(own[c] > 0);
  }
  // The same match without a network: the bots' actions through a fresh simulation.
  const MatchResult local = replayLocally(setup, r);
  CHECK(local.finalChecksum == r.result.finalChecksum);
  CHECK(local.winner == r.result.winner);
  CHECK(local.health[0] == r.result.health[0]);
  CHECK(local.health[1] == r.result.health[1]);
}

// A server on the in-process simulated network, driven in virtual time.
struct Ring {
  explicit Ring(ServerOptions o = {}, const std::string& link = "perfect", uint64_t seed = 5)
      : network(net::linkProfile(link), seed) {
    Content content = loadContent();
    content.rules.rounds = 1;
    content.rules.roundSeconds = 5;
    server = std::make_unique<MatchServer>(content, o, kQuiet, network.listen());
  }
  void join(NetPlayer& p) { p.connect(network.client(), clock); }
  // Run the server and players until `done` or `seconds` of virtual time; false on timeout.
  template <class Done>
  bool runUntil(std::vector<NetPlayer*> players, double seconds, Done done) {
    for (const double until = clock + seconds; clock < until;) {
      clock += 1e-3;
      server->update(clock);
      for (NetPlayer* p : players) p->update(clock);
      if (done()) return true;
    }
    return false;
  }
  net::SimNetwork network;
  double clock = 0;
  std::unique_ptr<MatchServer> server;
};

// contentHash: 0 keeps the content's own.
std::unique_ptr<NetPlayer> makePlayer(NetPlayerOptions po = {}, uint64_t contentHash = 0) {
  Content content = loadContent();
  content.controller.evaluationsPerTick = 4;
  content.controller.population = 4;
  content.controller.deadlineSeconds = 0;
  if (contentHash) content.hash = contentHash;
  return std::make_unique<NetPlayer>(content, po, kQuiet);
}

}  // namespace

TEST_CASE("a networked match on loopback plays to the end like the same match played locally", "[net][udp][match]") {
  const NetMatchSetup setup = shortMatch("perfect");
  const NetMatchReport r = runNetMatch(setup, kQuiet);
  checkMatch(setup, r);
  // That actions arrive in time on a clean link is pinned in virtual time (below), where
  // it does not depend on this machine's speed.
}

TEST_CASE("over real UDP through a lossy proxy a match completes and converges", "[net][udp][match][link]") {
  const NetMatchSetup setup = shortMatch("bad");
  const NetMatchReport r = runNetMatch(setup, kQuiet);
  checkMatch(setup, r);
  CHECK(r.link.dropped > 0);
  CHECK(r.link.duplicated > 0);
}

TEST_CASE("over the simulated network a match equals its local replay and is the same every run", "[netsim][match]") {
  NetMatchSetup setup = shortMatch("perfect");
  setup.transport = NetMatchSetup::Transport::Simulated;
  setup.speed = 1;
  const NetMatchReport a = runNetMatch(setup, kQuiet), b = runNetMatch(setup, kQuiet);
  checkMatch(setup, a);
  CHECK(a.players[0].snapshotsMissed == 0);  // a perfect link loses no snapshot
  CHECK(a.server.missingInputs[0] == 0);
  CHECK(a.server.missingInputs[1] == 0);
  // Virtual time: the same setup gives the same match, bit for bit.
  CHECK(a.result.finalChecksum == b.result.finalChecksum);
  CHECK(a.result.ticks == b.result.ticks);
  CHECK(a.sent[0] == b.sent[0]);
  CHECK(a.sent[1] == b.sent[1]);
}

TEST_CASE("matches complete and converge over impaired simulated links", "[netsim][match][link]") {
  for (const char* link : {"wan", "bad", "stress"}) {
    NetMatchSetup setup = shortMatch(link);
    setup.transport = NetMatchSetup::Transport::Simulated;
    const NetMatchReport r = runNetMatch(setup, kQuiet);
    checkMatch(setup, r);
    CHECK(r.link.dropped > 0);
    for (int c = 0; c < 2; ++c) CHECK(r.players[c].snapshotsMissed > 0);  // what the HUD shows as loss
    if (std::string(link) != "wan") CHECK(r.link.duplicated > 0);
  }
}

TEST_CASE("peers with another protocol, game version or content are refused with the reason", "[netsim]") {
  Ring s;
  struct Case {
    const char* what;
    NetPlayerOptions options;
    net::Reason reason;
    uint64_t contentHash = 0;
  };
  NetPlayerOptions protocol, version, content;
  protocol.protocol = net::kProtocolVersion + 1;
  version.gameVersion = "0.0.1";
  
  for (const Case& c : {Case{"protocol", protocol, net::Reason::ProtocolMismatch},
                        Case{"game version", version, net::Reason::GameMismatch},
                        Case{"content", content, net::Reason::ContentMismatch, 42}}) {
    INFO(c.what);
    auto p = makePlayer(c.options, c.contentHash);
    s.join(*p);
    REQUIRE(s.runUntil({p.get()}, 5, [&] { return p->status() == NetPlayer::Status::Refused; }));
    CHECK(p->refusal() == c.reason);
    CHECK_FALSE(p->refusalText().empty());
  }
  CHECK(s.server->playersConnected() == 0);
}

TEST_CASE("a third player becomes a spectator, or is refused when the seats are full", "[netsim]") {
  ServerOptions o;
  o.maxSpectators = 1;
  Ring s(o);
  NetPlayerOptions po;
  po.autoReady = false;
  auto a = makePlayer(po), b = makePlayer(po), c = makePlayer(po), d = makePlayer(po);
  std::vector<NetPlayer*> all{a.get(), b.get(), c.get(), d.get()};
  for (NetPlayer* p : all) {
    s.join(*p);
    s.runUntil(all, 5, [&] { return p->welcome().has_value() || p->status() == NetPlayer::Status::Refused; });
  }
  CHECK(a->slot() == 0);
  CHECK(b->slot() == 1);
  CHECK(c->status() == NetPlayer::Status::Spectating);
  CHECK(d->status() == NetPlayer::Status::Refused);
  CHECK(d->refusal() == net::Reason::MatchFull);
}

TEST_CASE("a player who drops out mid-match takes the slot back with its token", "[netsim]") {
  Ring s;
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return s.server->core().tickCount() > 20; }));
  const uint64_t token = red->token();
  red->disconnect();
  REQUIRE(s.runUntil({blue.get()}, 5, [&] { return s.server->playersConnected() == 1; }));
  NetPlayerOptions back;
  back.reconnectToken = token;
  auto again = makePlayer(back);
  s.join(*again);
  REQUIRE(s.runUntil({again.get(), blue.get()}, 5,
                   [&] { return again->status() == NetPlayer::Status::Playing; }));
  CHECK(again->slot() == 0);
  REQUIRE(s.runUntil({again.get(), blue.get()}, 30, [&] { return !s.server->results().empty(); }));
  CHECK_FALSE(s.server->results()[0].forfeit);
  CHECK(s.server->results()[0].ticks == 150);
}

TEST_CASE("a player who does not come back within the grace period forfeits", "[netsim]") {
  ServerOptions o;
  o.reconnectGrace = 0.5;
  Ring s(o);
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return s.server->core().tickCount() > 10; }));
  red->disconnect();
  REQUIRE(s.runUntil({blue.get()}, 5, [&] { return !s.server->results().empty(); }));
  CHECK(s.server->results()[0].forfeit);
  CHECK(s.server->results()[0].winner == 1);
  REQUIRE(s.runUntil({blue.get()}, 5, [&] { return blue->matchOver().has_value(); }));
  CHECK(blue->matchOver()->forfeit);
}

TEST_CASE("a server that stops after its last match first delivers the result to every player", "[netsim]") {
  // Regression: with --matches 1 the server closed as soon as the match ended, and on
  // a lossy link players saw "the server is shutting down" instead of the result.
  ServerOptions o;
  o.matches = 1;
  o.overDuration = 0;  // nothing after the result but the shutdown
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    INFO("seed " << seed);
    Ring s(o, "stress", seed);
    auto red = makePlayer(), blue = makePlayer();
    s.join(*red);
    REQUIRE(s.runUntil({red.get()}, 20, [&] { return red->slot() == 0; }));
    s.join(*blue);
    // What sparring-server's main loop does: update until finished(), then shut down.
    REQUIRE(s.runUntil({red.get(), blue.get()}, 60, [&] { return s.server->finished(); }));
    REQUIRE(s.server->results().size() == 1);
    s.server->shutdown();
    s.runUntil({red.get(), blue.get()}, 10, [&] {
      return red->status() == NetPlayer::Status::Disconnected && blue->status() == NetPlayer::Status::Disconnected;
    });
    for (NetPlayer* p : {red.get(), blue.get()}) {
      REQUIRE(p->matchOver().has_value());
      CHECK_FALSE(p->matchOver()->text.empty());  // the full result, not only the last snapshot's status
    }
  }
}

TEST_CASE("with no server to reach a player keeps trying, then gives up naming the address", "[netsim]") {
  net::SimNetwork nobody(net::linkProfile("perfect"), 1);  // nothing listens on its ports
  NetPlayerOptions po;
  po.connectSeconds = 7;
  std::vector<std::string> log;
  Content content = loadContent();
  NetPlayer p(content, po, [&](const std::string& l) { log.push_back(l); });
  double clock = 0;
  p.connect(nobody.client(), clock);
  while (clock < 6.5) p.update(clock += 1e-3);
  CHECK(p.status() == NetPlayer::Status::Connecting);
  int retries = 0;
  for (const auto& l : log) retries += l.find("no answer from sim:") != std::string::npos;
  CHECK(retries == 2);  // told every 3 s
  while (clock < 7.5) p.update(clock += 1e-3);
  CHECK(p.status() == NetPlayer::Status::Disconnected);
  CHECK(p.failure() == "no server answers at sim:27960 (3 attempts over 7 s)");
}

TEST_CASE("a player whose link dies takes its slot back by itself and the match goes on", "[netsim]") {
  Ring s;
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 10, [&] { return s.server->core().tickCount() > 20; }));
  s.network.sever(0, s.clock);  // red's cable
  bool wasReconnecting = false;
  REQUIRE(s.runUntil({red.get(), blue.get()}, 30, [&] {
    wasReconnecting = wasReconnecting || red->status() == NetPlayer::Status::Reconnecting;
    return !s.server->results().empty();
  }));
  CHECK(wasReconnecting);
  CHECK(red->stats().reconnects >= 1);
  CHECK(red->slot() == 0);
  CHECK_FALSE(s.server->results()[0].forfeit);
  CHECK(s.server->results()[0].ticks == 150);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return red->matchOver() && blue->matchOver(); }));
}

TEST_CASE("a player who comes back after the match ended still learns the result", "[netsim]") {
  Ring s;
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  // Red's cable goes 0.7 s before the end of the 5 s round; it notices 2 s later, after the end.
  REQUIRE(s.runUntil({red.get(), blue.get()}, 10, [&] { return s.server->core().tickCount() >= 130; }));
  s.network.sever(0, s.clock);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 20, [&] { return !s.server->results().empty(); }));
  CHECK_FALSE(red->matchOver().has_value());
  REQUIRE(s.runUntil({red.get(), blue.get()}, 20, [&] { return red->matchOver().has_value(); }));
  CHECK_FALSE(red->matchOver()->text.empty());  // the full result, sent on its reconnect
  CHECK(red->slot() == 0);
}

TEST_CASE("after a match the server returns to the lobby, plays a rematch and counts its matches", "[netsim]") {
  ServerOptions o;
  o.matches = 2;
  o.overDuration = 0.5;
  Ring s(o);
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  std::vector<net::Phase> phases{s.server->phase()};
  REQUIRE(s.runUntil({red.get(), blue.get()}, 60, [&] {
    if (s.server->phase() != phases.back()) phases.push_back(s.server->phase());
    return s.server->finished();
  }));
  using P = net::Phase;
  CHECK(phases == std::vector<P>{P::Lobby, P::Running, P::Over, P::Lobby, P::Running, P::Over});
  REQUIRE(s.server->results().size() == 2);
  CHECK(s.server->results()[1].ticks == 150);
  CHECK(s.server->core().tickCount() == 150);  // the rematch started from tick 0
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return red->matchOver() && blue->matchOver(); }));
  CHECK(red->lobby().matchesPlayed == 2);
  // Shutting down tells the players why.
  s.server->shutdown();
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return red->status() == NetPlayer::Status::Disconnected; }));
  CHECK(red->failure() == std::string("disconnected: ") + net::reasonText(net::Reason::ServerShutdown));
}

TEST_CASE("the input lead grows with the round trip and inputs arrive in time", "[netsim]") {
  auto leadOver = [](const char* link) {
    NetMatchSetup setup = shortMatch(link);
    setup.transport = NetMatchSetup::Transport::Simulated;
    setup.speed = 1;
    const NetMatchReport r = runNetMatch(setup, kQuiet);
    INFO(link << ": " << r.failure);
    REQUIRE(r.completed);
    for (int c = 0; c < 2; ++c) CHECK(r.server.missingInputs[c] <= 8);  // the lead covers the trip
    return std::max(r.lead[0], r.lead[1]);
  };
  const int perfect = leadOver("perfect"), far = leadOver("rtt100");
  // 100 ms round trip = 3 ticks at 30 Hz, on top of the input delay.
  CHECK(perfect <= 3);
  CHECK(far >= perfect + 3);
}

TEST_CASE("network set-up errors are clear exceptions", "[protocol]") {
  CHECK_THROWS_WITH(net::parseAddress("no such host!", 27960), Catch::Contains("no such host!"));
  CHECK_THROWS_WITH(net::parseAddress("127.0.0.1:99999", 27960), Catch::Contains("99999"));
  CHECK_THROWS_WITH(net::linkProfile("lan"), Catch::Contains("unknown link profile 'lan'") && Catch::Contains("perfect"));
  // A port already bound.
  net::ensureEnet();
  net::HostPtr first = net::createServerHost("127.0.0.1", 0, 4);
  const uint16_t taken = net::boundPort(first.get());
  CHECK_THROWS_WITH(net::createServerHost("127.0.0.1", taken, 4), Catch::Contains(std::to_string(taken)));
  net::SimNetwork sim(net::linkProfile("perfect"), 1);
  auto server = sim.listen(7);
  CHECK_THROWS_WITH(sim.listen(7), Catch::Contains("port 7 is taken"));
  // A scene that cannot be a match.
  Content content = loadContent();
  SceneDef one = content.scene;
  one.characters.resize(1);
  CHECK_THROWS_WITH(MatchCore(one, content.rules, Quantization::On), Catch::Contains("exactly two boxers"));
  SceneDef uneven = content.scene;
  uneven.characters[1].def = loadCharacter(assetPath("characters/hopper.json"));
  CHECK_THROWS_WITH(MatchCore(uneven, content.rules, Quantization::On), Catch::Contains("same number of DOFs"));
}

TEST_CASE("the lead adapts to what the server sees, even when the round-trip estimate is wrong", "[netsim]") {
  // A 100 ms round trip reported as 0: the first guess of the lead is the input delay
  // alone, so inputs arrive late until the lead grows by the slack the server reports.
  ServerOptions o;
  Ring s(o, "rtt100");
  s.network.setReportedRoundTrip(0);
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 30, [&] { return !s.server->results().empty(); }));
  INFO("leads " << red->lead() << ", " << blue->lead() << "; missing inputs " << s.server->stats().missingInputs[0] << ", "
                << s.server->stats().missingInputs[1]);
  CHECK(red->lead() >= 5);  // input delay 2 + the 3-tick round trip
  CHECK(blue->lead() >= 5);
  CHECK(s.server->stats().missingInputs[0] < 20);  // of 150 ticks: late only while it learned
  CHECK(s.server->stats().missingInputs[1] < 20);
}

TEST_CASE("the opponent models differ where they should and plans predicts a perfect link exactly", "[netsim][opponent]") {
  // The state a player predicts for its planned tick differs from the server's only by
  // the opponent's targets in between. On a perfect link every one of those ticks has
  // a received plan whose first action the opponent sent, so `plans` is exact (up to the
  // wire's quantization), `plan` holds in the gap before the newest plan, and `hold`
  // ignores the plans altogether.
  auto predictionError = [](OpponentPrediction model) {
    NetMatchSetup setup = shortMatch("perfect");
    setup.transport = NetMatchSetup::Transport::Simulated;
    setup.speed = 1;
    setup.opponentPrediction = model;
    const NetMatchReport r = runNetMatch(setup, kQuiet);
    INFO(opponentPredictionName(model) << ": " << r.failure);
    REQUIRE(r.completed);
    REQUIRE(r.players[0].predictionError.size() > 100);
    return std::max(median(r.players[0].predictionError), median(r.players[1].predictionError));
  };
  const double hold = predictionError(OpponentPrediction::Hold), plan = predictionError(OpponentPrediction::Plan),
               plans = predictionError(OpponentPrediction::Plans);
  INFO("median prediction error (m): hold " << hold << ", plan " << plan << ", plans " << plans);
  CHECK(plans < 1e-3);
  CHECK(plan > 10 * plans);
  CHECK(hold > plan);
}

TEST_CASE("a private server admits only players who prove its password and slows down guessing", "[netsim][password]") {
  ServerOptions o;
  o.password = "correct horse";
  Ring s(o);
  auto attempt = [&](const std::string& password) {
    NetPlayerOptions po;
    po.autoReady = false;
    po.password = password;
    auto p = makePlayer(po);
    s.join(*p);
    s.runUntil({p.get()}, 5, [&] { return p->welcome().has_value() || p->status() == NetPlayer::Status::Refused; });
    return p;
  };
  auto right = attempt("correct horse");
  CHECK(right->status() == NetPlayer::Status::Lobby);
  auto none = attempt("");
  CHECK(none->status() == NetPlayer::Status::Refused);
  CHECK(none->refusal() == net::Reason::WrongPassword);
  CHECK_THAT(none->refusalText(), Catch::Contains("needs a password"));
  auto wrong = attempt("correct hose");
  CHECK(wrong->status() == NetPlayer::Status::Refused);
  CHECK(wrong->refusalText() == "wrong password");
  CHECK(s.server->stats().wrongPasswords == 1);
  // From the same address right after a wrong guess, even the right one waits.
  auto hasty = attempt("correct horse");
  CHECK(hasty->status() == NetPlayer::Status::Refused);
  CHECK_THAT(hasty->refusalText(), Catch::Contains("too many wrong passwords"));
  s.runUntil({right.get()}, 1.1, [] { return false; });
  auto patient = attempt("correct horse");
  CHECK(patient->status() == NetPlayer::Status::Lobby);
  CHECK(patient->slot() == 1);
}
