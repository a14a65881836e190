// Networked matches: end to end over real UDP on loopback (a clean link and a lossy
// proxy), and the game logic over the in-process simulated network in virtual time
// (impaired links, handshake refusals, spectators, reconnects, forfeits, the end of a
// server's last match, giving up on an absent server): fast and deterministic.
#include <catch2/catch.hpp>
#include <algorithm>
#include <chrono>
#include <thread>

#include "controllers/boxer_settings.h"
#include "game/net/net_match_runner.h"
#include "game/stats.h"
#include "net/enet_host.h"
#include "net/join_password.h"
#include "net/sim_transport.h"
#include "net_test_support.h"

using namespace sparring;

namespace {

using test::kQuiet;
using test::now;

// Small budgets and half speed, so that the bots keep up even in a sanitizer build.
NetMatchOptions shortMatch(const std::string& link) {
  NetMatchOptions s;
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
void checkMatch(const NetMatchOptions& setup, const NetMatchReport& r) {
  const bool virtualTime = setup.transport == NetMatchOptions::Transport::Simulated;
  INFO("link " << setup.link.name << ": " << r.failure);
  REQUIRE(r.completed);
  // The round runs its 150 ticks unless a knock-out ends it sooner (or on its last tick).
  const bool knockout = r.result.outcome == MatchOutcome::KnockOut;
  INFO("ticks " << r.result.ticks << (knockout ? ", knock-out" : ""));
  if (knockout) CHECK(r.result.ticks <= 150);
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
  explicit Ring(ServerOptions o = {}, const std::string& link = "perfect", uint64_t seed = 5,
                std::function<void(Content&)> edit = {})
      : network(net::linkProfile(link), seed) {
    Content content = loadContent();
    content.rules.rounds = 1;
    content.rules.roundSeconds = 5;
    if (edit) edit(content);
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
  const NetMatchOptions setup = shortMatch("perfect");
  const NetMatchReport r = runNetMatch(setup, kQuiet);
  checkMatch(setup, r);
  // That actions arrive in time on a clean link is pinned in virtual time (below), where
  // it does not depend on this machine's speed.
}

TEST_CASE("over real UDP through a lossy proxy a match completes and converges", "[net][udp][match][link]") {
  const NetMatchOptions setup = shortMatch("bad");
  const NetMatchReport r = runNetMatch(setup, kQuiet);
  checkMatch(setup, r);
  CHECK(r.link.dropped > 0);
  CHECK(r.link.duplicated > 0);
}

TEST_CASE("over the simulated network a match equals its local replay and is the same every run", "[netsim][match]") {
  NetMatchOptions setup = shortMatch("perfect");
  setup.transport = NetMatchOptions::Transport::Simulated;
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
    NetMatchOptions setup = shortMatch(link);
    setup.transport = NetMatchOptions::Transport::Simulated;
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
  NetPlayerOptions protocol, older, version, content;
  protocol.protocol = net::kProtocolVersion + 1;
  older.protocol = 3;  // before commands rode on inputs and snapshots
  version.gameVersion = "0.0.1";
  
  for (const Case& c : {Case{"protocol", protocol, net::Reason::ProtocolMismatch}, Case{"older protocol", older, net::Reason::ProtocolMismatch},
                        Case{"game version", version, net::Reason::GameMismatch},
                        Case{"content", content, net::Reason::ContentMismatch, 42}}) {
    INFO(c.what);
    auto p = makePlayer(c.options, c.contentHash);
    s.join(*p);
    REQUIRE(s.runUntil({p.get()}, 5, [&] { return p->status() == NetPlayer::Status::Refused; }));
    CHECK(p->refusal() == c.reason);
    CHECK_FALSE(p->refusalText().empty());
    if (c.options.protocol == 3)
      CHECK_THAT(p->refusalText(), Catch::Contains("protocol " + std::to_string(net::kProtocolVersion)) && Catch::Contains("3"));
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

TEST_CASE("players of a server that died mid-match join the restarted one and play its match to the end", "[netsim]") {
  // Once, a client back from a dead server kept the old match's snapshot: a Running
  // phase that hid the new server's lobby, so it never said Ready (scripts/chaos.py kill).
  Ring s;
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 10, [&] { return s.server->core().tickCount() > 60; }));
  // kill -9: both links go silent, and a new server process comes up on the port.
  s.network.sever(0, s.clock);
  s.network.sever(1, s.clock);
  s.server.reset();
  Content content = loadContent();
  content.rules.rounds = 1;
  content.rules.roundSeconds = 5;
  s.server = std::make_unique<MatchServer>(content, ServerOptions{}, kQuiet, s.network.listen());
  REQUIRE(s.runUntil({red.get(), blue.get()}, 40, [&] { return !s.server->results().empty(); }));
  CHECK(s.server->results()[0].ticks >= 100);  // a whole match (or a knock-out in it), not a leftover
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return red->matchOver() && blue->matchOver(); }));
  CHECK(red->stats().divergences == 0);
  CHECK(blue->stats().divergences == 0);
}

TEST_CASE("a player who came while the seats were taken sits down when one frees, and plays", "[netsim]") {
  // Once, whoever came in the seconds after a forfeit stayed a spectator for good
  // (scripts/chaos.py dead-client): the dead player's seat freed only after it sat down.
  ServerOptions o;
  o.reconnectGrace = 1;
  Ring s(o);
  auto red = makePlayer(), blue = makePlayer(), third = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 10, [&] { return s.server->core().tickCount() > 20; }));
  s.join(*third);
  REQUIRE(s.runUntil({red.get(), blue.get(), third.get()}, 5, [&] { return third->status() == NetPlayer::Status::Spectating; }));
  s.network.sever(0, s.clock);  // red is gone for good
  red.reset();
  REQUIRE(s.runUntil({blue.get(), third.get()}, 20, [&] { return !s.server->results().empty(); }));
  CHECK(s.server->results()[0].forfeit);
  REQUIRE(s.runUntil({blue.get(), third.get()}, 30, [&] { return s.server->results().size() == 2; }));
  CHECK(third->slot() == 0);
  CHECK_FALSE(s.server->results()[1].forfeit);
  REQUIRE(s.runUntil({blue.get(), third.get()}, 5, [&] { return third->matchOver(); }));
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

TEST_CASE("a player who reconnects after a match it heard the end of does not hear a second one", "[netsim]") {
  // The server sends the last result again to a player of it who comes back; a client
  // that forgot it had heard it would count it twice (sparring-bot --matches, the soak's
  // result counts). Only another server run makes a client forget the last match.
  ServerOptions o;
  o.overDuration = 0.5;
  Ring s(o);
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.join(*blue);
  int heard = 0;
  bool wasOver = false;
  auto count = [&] {
    const bool over = red->matchOver().has_value();
    if (over && !wasOver) ++heard;
    wasOver = over;
  };
  REQUIRE(s.runUntil({red.get(), blue.get()}, 20, [&] { count(); return red->matchOver().has_value(); }));
  REQUIRE(s.runUntil({red.get(), blue.get()}, 2, [&] { count(); return s.server->phase() == net::Phase::Lobby; }));
  const uint64_t seatToken = red->token();
  s.network.sever(0, s.clock);  // red's link dies in the lobby, and it comes back...
  s.runUntil({blue.get()}, 3, [] { return false; });  // ...after the server gave its seat up (a new token)
  bool reconnected = false;
  s.runUntil({red.get(), blue.get()}, 10, [&] {
    count();
    reconnected = reconnected || red->status() == NetPlayer::Status::Reconnecting;
    return reconnected && s.server->phase() == net::Phase::Running && s.server->core().tickCount() > 10;
  });
  CHECK(reconnected);
  CHECK(red->token() != seatToken);  // a new seat, and the result sent again
  CHECK(heard == 1);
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
    NetMatchOptions setup = shortMatch(link);
    setup.transport = NetMatchOptions::Transport::Simulated;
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
  net::HostPtr first = net::createServerHost("127.0.0.1", 0, 4, 4);
  const uint16_t taken = net::boundPort(first.get());
  CHECK_THROWS_WITH(net::createServerHost("127.0.0.1", taken, 4, 4), Catch::Contains(std::to_string(taken)));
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
  auto predictionError = [](OpponentPrediction model, CommitmentMode commitment = CommitmentMode::Deviation) {
    NetMatchOptions setup = shortMatch("perfect");
    setup.transport = NetMatchOptions::Transport::Simulated;
    setup.speed = 1;
    setup.bots.opponentPrediction = model;
    setup.commitment = loadContent().controller.commitment;
    setup.commitment->mode = commitment;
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
  CHECK(predictionError(OpponentPrediction::Plans, CommitmentMode::Off) < 1e-3);  // committed or not
  CHECK(plan > 10 * plans);
  CHECK(hold > plan);
}

TEST_CASE("over a wan link committed plans show the opponent where it will be", "[netsim][opponent][commitment]") {
  // Without commitment the opponent's plan random-walks from tick to tick, so the plan that
  // reached a player says little about the ~9 ticks it must predict; committed, it is what
  // the opponent does (docs/netcode.md: 235 mm against about 50, medians of 10 runs).
  auto predictionError = [](CommitmentMode mode) {
    NetMatchOptions setup = shortMatch("wan");
    setup.transport = NetMatchOptions::Transport::Simulated;
    setup.speed = 1;
    setup.evaluations = 8, setup.population = 8, setup.seed = 1;
    setup.commitment = loadContent().controller.commitment;
    setup.commitment->mode = mode;
    const NetMatchReport r = runNetMatch(setup, kQuiet);
    REQUIRE(r.completed);
    return std::max(median(r.players[0].predictionError), median(r.players[1].predictionError));
  };
  const double off = predictionError(CommitmentMode::Off), committed = predictionError(CommitmentMode::Deviation);
  INFO("median prediction error (m): off " << off << ", committed " << committed);
  CHECK(committed < 0.5 * off);
}

TEST_CASE("a private server admits only players who prove its password", "[netsim][password]") {
  ServerOptions o;
  o.password = "correct horse";
  Ring s(o);
  auto attempt = [&](const std::string& password, const std::string& name = "player") {
    NetPlayerOptions po;
    po.autoReady = false;
    po.password = password;
    po.name = name;
    auto p = makePlayer(po);
    s.join(*p);
    s.runUntil({p.get()}, 5, [&] { return p->welcome().has_value() || p->status() == NetPlayer::Status::Refused; });
    return p;
  };
  auto right = attempt("correct horse");
  CHECK(right->status() == NetPlayer::Status::Lobby);
  auto wrong = attempt("correct hose");
  CHECK(wrong->status() == NetPlayer::Status::Refused);
  CHECK(wrong->refusalText().rfind("wrong password", 0) == 0);
  // Right after a wrong guess from the same address, a player without a password is
  // told what the server needs, not that its address guessed wrong too often.
  auto none = attempt("");
  CHECK(none->status() == NetPlayer::Status::Refused);
  CHECK(none->refusal() == net::Reason::WrongPassword);
  CHECK_THAT(none->refusalText(), Catch::Contains("needs a password"));
  // A name longer than the Hello carries: the run covers the name as sent (a proof once
  // covered the full name, and the server, seeing 32 bytes, refused the right password).
  auto longName = attempt("correct horse", std::string(40, 'x') + "\xc3\xa9");
  CHECK(longName->status() == NetPlayer::Status::Lobby);
  // The wrong password was one online guess: its client cannot know before the server says so.
  CHECK(s.server->connectionStats().wrongPasswords == 1);
}

namespace {

// A client's end driven by hand over the simulated network: it says what it likes and
// keeps what it hears.
struct RawSimClient {
  std::unique_ptr<net::ClientTransport> link;
  net::Shape shape;
  std::vector<net::Message> heard;
  bool connected = false, closed = false;
  RawSimClient(Ring& ring, const std::string& host) : link(ring.network.client(net::kDefaultPort, host)) {
    shape = ring.server->core().shape();
    link->open(ring.clock);
  }
  void poll(double now) {
    net::TransportEvent e;
    while (link->isOpen() && link->poll(now, e)) {
      if (e.type == net::TransportEvent::Type::Connect) connected = true;
      if (e.type == net::TransportEvent::Type::Disconnect) closed = true;
      if (e.type == net::TransportEvent::Type::Receive)
        if (auto m = net::decode(e.bytes, shape)) heard.push_back(*m);
    }
  }
  void say(const net::Message& m) { link->sendMessage(link->server(), net::kControlChannel, m, shape); }
  template <class T> int count() const {
    return static_cast<int>(std::count_if(heard.begin(), heard.end(), [](const net::Message& m) { return std::holds_alternative<T>(m); }));
  }
  template <class T> const T* last() const {
    for (auto it = heard.rbegin(); it != heard.rend(); ++it)
      if (auto* t = std::get_if<T>(&*it)) return t;
    return nullptr;
  }
};

net::Hello validHello(const std::string& name = "raw", net::Role role = net::Role::Player) {
  net::Hello h;
  h.gameVersion = gameVersion();
  h.contentHash = loadContent().hash;
  h.role = role;
  h.name = name;
  h.clientNonce = net::randomNonce();
  return h;
}

void runRaw(Ring& ring, std::vector<RawSimClient*> raws, double seconds, std::vector<NetPlayer*> players = {}) {
  for (const double until = ring.clock + seconds; ring.clock < until;) {
    ring.clock += 1e-3;
    ring.server->update(ring.clock);
    for (RawSimClient* r : raws) r->poll(ring.clock);
    for (NetPlayer* p : players) p->update(ring.clock);
  }
}

}  // namespace

TEST_CASE("a Hello alone gets a challenge, never a Welcome or snapshots: a spoofed address receives nothing else", "[netsim][hostile]") {
  ServerOptions o;
  o.handshakeTimeout = 2;
  Ring ring(o);
  RawSimClient spoofed(ring, "203.0.113.5");  // says Hello, never hears (it is not at that address)
  runRaw(ring, {&spoofed}, 0.1);
  REQUIRE(spoofed.connected);
  spoofed.say(validHello("spoofed", net::Role::Spectator));
  runRaw(ring, {&spoofed}, 0.5);
  CHECK(spoofed.count<net::Challenge>() == 1);
  CHECK(spoofed.count<net::Welcome>() == 0);
  CHECK(spoofed.count<net::Snapshot>() == 0);
  CHECK(ring.server->spectators() == 0);
  runRaw(ring, {&spoofed}, 2.0);  // it cannot answer: dropped at the handshake deadline
  CHECK(ring.server->connectionStats().handshakeTimeouts == 1);
  // A guessed echo is refused.
  RawSimClient guesser(ring, "203.0.113.6");
  runRaw(ring, {&guesser}, 0.1);
  guesser.say(validHello("guesser", net::Role::Spectator));
  guesser.say(net::Answer{});  // before the challenge arrived: all zeros
  runRaw(ring, {&guesser}, 0.5);
  CHECK(guesser.count<net::Welcome>() == 0);
  CHECK(ring.server->connectionStats().badEchoes == 1);
  // The echo of the challenge it heard lets a real client in.
  RawSimClient honest(ring, "198.51.100.1");
  runRaw(ring, {&honest}, 0.1);
  honest.say(validHello("honest", net::Role::Spectator));
  runRaw(ring, {&honest}, 0.2);
  REQUIRE(honest.last<net::Challenge>());
  honest.say(net::Answer{honest.last<net::Challenge>()->serverNonce, {}});
  runRaw(ring, {&honest}, 0.2);
  CHECK(honest.count<net::Welcome>() == 1);
  CHECK(ring.server->spectators() == 1);
}

TEST_CASE("a server that does not know the password gets one guess a connection and no player: the client joins only after a right Confirm", "[netsim][password]") {
  const bool confirmsWithJunk = GENERATE(false, true);
  net::SimNetwork network(net::linkProfile("perfect"), 3);
  auto rogue = network.listen();  // answers like a private server, with a guessed password
  NetPlayerOptions po;
  po.password = "correct horse";
  auto p = makePlayer(po);
  p->connect(network.client(), 0);
  const net::Shape shape = MatchCore::shapeOf(World(loadContent().scene));
  const net::Salt salt = net::randomSalt();
  const net::PasswordKey guess = net::passwordKey("correct horses", salt);
  std::optional<net::JoinPake> pake;
  int answers = 0, rightGuesses = 0;
  net::PeerId peer = 0;
  for (double t = 0; t < 3 && p->status() != NetPlayer::Status::Refused; t += 1e-3) {
    net::TransportEvent e;
    while (rogue->poll(t, e)) {
      if (e.type == net::TransportEvent::Type::Connect) peer = e.peer;
      if (e.type != net::TransportEvent::Type::Receive) continue;
      auto m = net::decode(e.bytes, shape);
      REQUIRE(m);
      if (auto* hello = std::get_if<net::Hello>(&*m)) {
        net::Challenge c;
        c.serverNonce = net::randomNonce();
        c.password = true;
        c.salt = salt;
        pake.emplace(net::JoinPake::Side::Server, guess, hello->clientNonce, c.serverNonce, hello->name);
        c.share = pake->share();
        rogue->sendMessage(peer, net::kControlChannel, c, shape);
      }
      if (auto* a = std::get_if<net::Answer>(&*m)) {
        ++answers;
        if (pake->receive(a->share) && pake->confirms(a->tag)) ++rightGuesses;
        // It cannot confirm the key: it sends a tag of its own making, or none, and welcomes.
        if (confirmsWithJunk) rogue->sendMessage(peer, net::kControlChannel, net::Confirm{pake->tag()}, shape);
        net::Welcome w;
        w.slot = 0;
        w.tickHz = 30;
        rogue->sendMessage(peer, net::kControlChannel, w, shape);
      }
    }
    p->update(t);
  }
  CHECK(p->status() == NetPlayer::Status::Refused);
  CHECK_FALSE(p->welcome().has_value());
  CHECK_THAT(p->refusalText(), Catch::Contains(confirmsWithJunk ? "could not prove" : "before the handshake was done"));
  CHECK(answers == 1);       // one online guess for this connection...
  CHECK(rightGuesses == 0);  // ...and it was wrong
}

TEST_CASE("wrong passwords from parallel connections of one host draw on one small bucket", "[netsim][password]") {
  ServerOptions o;
  o.password = "correct horse";
  o.maxPeersPerHost = 8;  // all eight get their challenge: the bucket, not the cap, is what this tests
  Ring ring(o);
  std::vector<std::unique_ptr<RawSimClient>> raws;
  std::vector<RawSimClient*> all;
  for (int i = 0; i < 8; ++i) all.push_back(raws.emplace_back(std::make_unique<RawSimClient>(ring, "198.51.100.7")).get());
  runRaw(ring, all, 0.1);
  for (RawSimClient* r : all) r->say(validHello("guesser", net::Role::Spectator));
  runRaw(ring, all, 0.2);
  // Every connection has its challenge before any guess: the old back-off, checked only
  // at the Hello, let all eight guesses through.
  for (RawSimClient* r : all) {
    REQUIRE(r->last<net::Challenge>());
    net::Answer guess;
    guess.serverNonce = r->last<net::Challenge>()->serverNonce;
    guess.share = r->last<net::Challenge>()->share;  // a group element, of a run with some other password
    guess.tag = net::Tag{9};
    r->say(guess);
  }
  runRaw(ring, all, 0.3);
  CHECK(ring.server->connectionStats().wrongPasswords == 5);
  CHECK(ring.server->connectionStats().guessesRefused == 3);
  // Another host is not held back by it.
  NetPlayerOptions po;
  po.password = "correct horse";
  auto player = makePlayer(po);
  player->connect(ring.network.client(net::kDefaultPort, "192.0.2.1"), ring.clock);
  ring.runUntil({player.get()}, 5, [&] { return player->welcome().has_value() || player->status() == NetPlayer::Status::Refused; });
  CHECK(player->status() == NetPlayer::Status::Lobby);
}

TEST_CASE("one host holds at most max-per-address connections and others still get in", "[netsim][hostile]") {
  ServerOptions o;
  o.maxPeersPerHost = 4;
  Ring ring(o);
  std::vector<std::unique_ptr<RawSimClient>> raws;
  std::vector<RawSimClient*> all;
  for (int i = 0; i < 10; ++i) all.push_back(raws.emplace_back(std::make_unique<RawSimClient>(ring, "198.51.100.9")).get());
  runRaw(ring, all, 0.3);
  CHECK(ring.server->connectionStats().hostLimited == 6);
  const int refused = static_cast<int>(std::count_if(all.begin(), all.end(), [](RawSimClient* r) { return r->last<net::Refuse>() != nullptr; }));
  CHECK(refused == 6);
  CHECK_THAT(all.back()->last<net::Refuse>()->text, Catch::Contains("too many connections from this address"));
  NetPlayerOptions po;
  auto player = makePlayer(po);
  player->connect(ring.network.client(net::kDefaultPort, "192.0.2.2"), ring.clock);
  ring.runUntil({player.get()}, 3, [&] { return player->welcome().has_value(); });
  CHECK(player->status() == NetPlayer::Status::Lobby);
}

TEST_CASE("a repeated Ready changes nothing, and toggles draw on a budget: bounded log lines and broadcasts", "[netsim]") {
  std::vector<std::string> lines;
  net::SimNetwork network(net::linkProfile("perfect"), 5);
  Content content = loadContent();
  MatchServer server(content, {}, [&](const std::string& l) { lines.push_back(l); }, network.listen());
  auto link = network.client();
  const net::Shape shape = server.core().shape();
  link->open(0);
  std::vector<net::Message> heard;
  auto run = [&](double& t, double seconds) {
    for (const double until = t + seconds; t < until; t += 1e-3) {
      server.update(t);
      net::TransportEvent e;
      while (link->poll(t, e))
        if (e.type == net::TransportEvent::Type::Receive)
          if (auto m = net::decode(e.bytes, shape)) heard.push_back(*m);
    }
  };
  double t = 0;
  run(t, 0.1);
  link->sendMessage(link->server(), net::kControlChannel, validHello("ann"), shape);
  run(t, 0.1);
  auto challenge = std::find_if(heard.begin(), heard.end(), [](const net::Message& m) { return std::holds_alternative<net::Challenge>(m); });
  REQUIRE(challenge != heard.end());
  link->sendMessage(link->server(), net::kControlChannel, net::Answer{std::get<net::Challenge>(*challenge).serverNonce, {}}, shape);
  run(t, 0.1);
  const auto lobbies = [&] { return std::count_if(heard.begin(), heard.end(), [](const net::Message& m) { return std::holds_alternative<net::LobbyStatus>(m); }); };
  const long before = lobbies();
  for (int i = 0; i < 100; ++i) link->sendMessage(link->server(), net::kControlChannel, net::Ready{true}, shape);
  run(t, 0.3);
  CHECK(std::count_if(lines.begin(), lines.end(), [](const std::string& l) { return l.find("is ready") != std::string::npos; }) == 1);
  CHECK(lobbies() == before + 1);
  CHECK(server.stats().readyRepeats == 99);
  // Toggles: a burst is taken, the rest ignored until the budget refills, then summed up.
  const long lobbiesBefore = lobbies();
  for (int i = 0; i < 100; ++i) link->sendMessage(link->server(), net::kControlChannel, net::Ready{i % 2 == 1}, shape);
  run(t, 0.3);
  CHECK(lobbies() - lobbiesBefore <= 4);
  CHECK(server.stats().readyTogglesIgnored >= 45);  // half of them repeat the state that stuck
  run(t, 2.5);
  link->sendMessage(link->server(), net::kControlChannel, net::Ready{false}, shape);
  link->sendMessage(link->server(), net::kControlChannel, net::Ready{true}, shape);
  run(t, 0.3);
  CHECK(std::count_if(lines.begin(), lines.end(), [](const std::string& l) { return l.find("toggled Ready too often") != std::string::npos; }) == 1);
  CHECK(std::count_if(lines.begin(), lines.end(), [](const std::string& l) { return l.find("ready") != std::string::npos; }) <= 8);
}

TEST_CASE("a client's per-tick samples stay bounded however long it plays", "[protocol]") {
  std::vector<double> samples;
  const size_t n = 3 * NetPlayerStats::kMaxSamples;
  for (size_t i = 0; i < n; ++i) NetPlayerStats::keep(samples, static_cast<double>(i));
  CHECK(samples.size() <= NetPlayerStats::kMaxSamples);
  CHECK(samples.size() >= NetPlayerStats::kMaxSamples * 3 / 4);
  CHECK(samples.back() == static_cast<double>(n - 1));  // the newest kept
}

TEST_CASE("the server's tick timings stay bounded however long it runs", "[protocol]") {
  ServerStats stats;
  for (size_t i = 0; i < 3 * ServerStats::kTickCpuSamples; ++i) stats.addTickCpu(static_cast<double>(i));
  CHECK(stats.tickCpuSeconds.size() == ServerStats::kTickCpuSamples);
  // The latest ones are kept.
  CHECK(*std::min_element(stats.tickCpuSeconds.begin(), stats.tickCpuSeconds.end()) == 2.0 * ServerStats::kTickCpuSamples);
}

TEST_CASE("a private server's status names no players", "[netsim][password]") {
  ServerOptions o;
  o.password = "correct horse";
  Ring ring(o);
  NetPlayerOptions po;
  po.password = "correct horse";
  po.name = "ann";
  auto p = makePlayer(po);
  ring.join(*p);
  REQUIRE(ring.runUntil({p.get()}, 5, [&] { return p->welcome().has_value(); }));
  const net::ServerStatus st = ring.server->status();
  CHECK(st.players[0] == "(private)");
  CHECK(st.players[1].empty());  // a free seat is still shown as free
}

namespace {

// A client's link that passes everything to the one inside it; the links below change
// what they must.
class ForwardingLink : public net::ClientTransport {
 public:
  explicit ForwardingLink(std::unique_ptr<net::ClientTransport> inner) : inner_(std::move(inner)) {}
  void open(double now) override { inner_->open(now); }
  void close() override { inner_->close(); }
  bool isOpen() const override { return inner_->isOpen(); }
  net::PeerId server() const override { return inner_->server(); }
  std::string serverAddress() const override { return inner_->serverAddress(); }
  bool poll(double now, net::TransportEvent& e) override { return inner_->poll(now, e); }
  void send(net::PeerId p, net::Channel c, std::span<const uint8_t> b) override { inner_->send(p, c, b); }
  void disconnect(net::PeerId p, uint32_t r, Close w) override { inner_->disconnect(p, r, w); }
  void flush() override { inner_->flush(); }
  std::string address(net::PeerId p) const override { return inner_->address(p); }
  double roundTripMs(net::PeerId p) const override { return inner_->roundTripMs(p); }
  bool deliveredAll(net::PeerId p) const override { return inner_->deliveredAll(p); }
  uint64_t bytesSent() const override { return inner_->bytesSent(); }
  uint64_t bytesReceived() const override { return inner_->bytesReceived(); }

 protected:
  std::unique_ptr<net::ClientTransport> inner_;
};

// A client's link that still says it is connected but hears nothing after `deafAt`: a
// server that dropped the player without a word (ENet on a lossy link times a peer out
// on the server's side; the client, sending only unreliable inputs, has nothing to
// time out on).
class DeafLink : public ForwardingLink {
 public:
  DeafLink(std::unique_ptr<net::ClientTransport> inner, double deafAt) : ForwardingLink(std::move(inner)), deafAt_(deafAt) {}
  void open(double now) override { inner_->open(now), reopened_ = now >= deafAt_; }
  bool poll(double now, net::TransportEvent& e) override {
    while (inner_->poll(now, e)) {
      if (now >= deafAt_ && !reopened_ && e.type == net::TransportEvent::Type::Receive) continue;
      return true;
    }
    return false;
  }

 private:
  double deafAt_;
  bool reopened_ = false;  // a fresh connection after the silence hears again
};

// A client's link on which one connection attempt (the `stalled`-th, from 1) stalls: it
// reports the connection made, but nothing sent arrives and nothing comes back. That is
// ENet's view when the server's end never completed (its acknowledgement lost), so the
// server neither answers nor times the attempt out.
class StallingLink : public ForwardingLink {
 public:
  StallingLink(std::unique_ptr<net::ClientTransport> inner, int stalled) : ForwardingLink(std::move(inner)), stalled_(stalled) {}
  void open(double now) override {
    stalling_ = ++attempts_ == stalled_;
    if (stalling_) inner_->close(), connectPending_ = true;
    else inner_->open(now);
  }
  void close() override { inner_->close(), stalling_ = false; }
  bool isOpen() const override { return stalling_ || inner_->isOpen(); }
  bool poll(double now, net::TransportEvent& e) override {
    if (!stalling_) return inner_->poll(now, e);
    if (!connectPending_) return false;
    connectPending_ = false;
    e = {};
    e.type = net::TransportEvent::Type::Connect;
    e.peer = server();
    return true;
  }
  void send(net::PeerId p, net::Channel c, std::span<const uint8_t> b) override {
    if (!stalling_) inner_->send(p, c, b);
  }
  void disconnect(net::PeerId p, uint32_t r, Close w) override { stalling_ ? close() : inner_->disconnect(p, r, w); }
  int attempts() const { return attempts_; }

 private:
  int stalled_, attempts_ = 0;
  bool stalling_ = false, connectPending_ = false;
};

}  // namespace

TEST_CASE("a player who hears nothing during a match reconnects instead of playing blind", "[netsim]") {
  Ring s;
  auto red = makePlayer(), blue = makePlayer();
  red->connect(std::make_unique<DeafLink>(s.network.client(), 3.0), s.clock);
  REQUIRE(s.runUntil({red.get()}, 2, [&] { return red->slot() == 0; }));
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 1, [&] { return red->status() == NetPlayer::Status::Playing; }));
  REQUIRE(s.clock < 3.0);
  bool wasReconnecting = false;
  REQUIRE(s.runUntil({red.get(), blue.get()}, 9, [&] {
    wasReconnecting = wasReconnecting || red->status() == NetPlayer::Status::Reconnecting;
    return wasReconnecting && red->status() == NetPlayer::Status::Playing;
  }));
  CHECK(s.clock < 3.0 + 5 + 3);  // noticed within the silence limit, back in soon after
  CHECK(red->slot() == 0);
}

TEST_CASE("a connection attempt that stalls after connecting is started over, also when reconnecting", "[netsim]") {
  SECTION("joining") {
    Ring s;
    auto red = makePlayer();
    auto link = std::make_unique<StallingLink>(s.network.client(), 1);
    StallingLink* stalling = link.get();
    red->connect(std::move(link), s.clock);
    REQUIRE(s.runUntil({red.get()}, 10, [&] { return red->slot() == 0; }));
    CHECK(stalling->attempts() == 2);
  }
  SECTION("taking the slot back during a match") {
    Ring s;
    auto red = makePlayer(), blue = makePlayer();
    // The server goes deaf at 3 s; the first attempt to reconnect stalls.
    red->connect(std::make_unique<StallingLink>(std::make_unique<DeafLink>(s.network.client(), 3.0), 2), s.clock);
    REQUIRE(s.runUntil({red.get()}, 2, [&] { return red->slot() == 0; }));
    s.join(*blue);
    REQUIRE(s.runUntil({red.get(), blue.get()}, 1, [&] { return red->status() == NetPlayer::Status::Playing; }));
    bool wasReconnecting = false;
    REQUIRE(s.runUntil({red.get(), blue.get()}, 14, [&] {
      wasReconnecting = wasReconnecting || red->status() == NetPlayer::Status::Reconnecting;
      return wasReconnecting && red->status() == NetPlayer::Status::Playing;
    }));
    CHECK(red->slot() == 0);
    CHECK(red->stats().reconnects >= 2);  // the stalled attempt, then the one that got back in
  }
}

TEST_CASE("a match whose state stops encoding ends without a result, and the server goes on", "[netsim]") {
  // Gravity that throws the boxers past float range within a tick: the state no longer
  // encodes, which used to throw out of MatchServer::update and end the process.
  Ring s({}, "perfect", 5, [](Content& c) { c.scene.gravity = {0, 0, -1e43}; });
  auto red = makePlayer(), blue = makePlayer();
  s.join(*red);
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 10, [&] { return !s.server->results().empty(); }));
  const MatchResult& r = s.server->results()[0];
  CHECK_THAT(r.abandoned, Catch::Contains("does not encode"));
  CHECK(r.winner == -1);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return red->matchOver().has_value(); }));
  CHECK_THAT(red->matchOver()->text, Catch::Contains("abandoned"));
  CHECK(red->matchOver()->status.winner == -1);
  s.runUntil({red.get(), blue.get()}, 10, [] { return false; });  // rematches fail the same way; the server stays up
  CHECK(s.server->results().size() >= 2);
}

TEST_CASE("a seated player who is not ready while the opponent waits gives the seat up after the lobby timeout", "[netsim]") {
  ServerOptions o;
  o.lobbyTimeout = 2;
  Ring s(o);
  NetPlayerOptions idle;
  idle.autoReady = false;
  auto red = makePlayer(), blue = makePlayer(idle);
  s.join(*red);
  REQUIRE(s.runUntil({red.get()}, 5, [&] { return red->slot() == 0; }));
  s.runUntil({red.get()}, 3, [] { return false; });  // alone, red waits as long as it likes
  s.join(*blue);
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return blue->slot() == 1; }));
  const double seated = s.clock;
  REQUIRE(s.runUntil({red.get(), blue.get()}, 5, [&] { return blue->status() == NetPlayer::Status::Refused; }));
  CHECK(s.clock - seated >= 2);
  CHECK_THAT(blue->refusalText(), Catch::Contains("not ready within 2 s"));
  REQUIRE(s.runUntil({red.get()}, 2, [&] { return s.server->playersConnected() == 1; }));
  CHECK(red->slot() == 0);
  // The seat is free: the next player sits down and the match starts.
  auto next = makePlayer();
  s.join(*next);
  REQUIRE(s.runUntil({red.get(), next.get()}, 5, [&] { return next->status() == NetPlayer::Status::Playing; }));
}
