// Networked matches end to end over real UDP on loopback: a server and two bot
// players, over a clean link and over simulated bad ones; handshake refusals,
// spectators, reconnects; hostile peers and floods.
#include <catch2/catch.hpp>
#include <chrono>
#include <thread>

#include "controllers/boxer_settings.h"
#include "game/net/net_match_runner.h"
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
  s.speed = 0.5;
  s.roundSeconds = 5;
  s.rounds = 1;
  s.seed = 3;
  return s;
}

// What every networked match must satisfy, whatever the link did.
void checkMatch(const NetMatchSetup& setup, const NetMatchReport& r) {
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
    CHECK(own[c] > static_cast<long>(r.result.ticks) * 2 / 3);  // most ticks had the player's own action
  }
  // The same match without a network: the bots' actions through a fresh simulation.
  const MatchResult local = replayLocally(setup, r);
  CHECK(local.finalChecksum == r.result.finalChecksum);
  CHECK(local.winner == r.result.winner);
  CHECK(local.health[0] == r.result.health[0]);
  CHECK(local.health[1] == r.result.health[1]);
}

struct Server {
  explicit Server(ServerOptions o = {}) {
    Content content = loadContent();
    o.port = 0;
    content.rules.rounds = 1;
    content.rules.roundSeconds = 5;
    server = std::make_unique<MatchServer>(content, o, kQuiet);
  }
  std::unique_ptr<MatchServer> server;
};

// contentHash: 0 keeps the content's own.
std::unique_ptr<NetPlayer> makePlayer(NetPlayerOptions po = {}, uint64_t contentHash = 0) {
  Content content = loadContent();
  content.controller.evaluationsPerTick = 4;
  content.controller.deadlineSeconds = 0;
  if (contentHash) content.hash = contentHash;
  return std::make_unique<NetPlayer>(content, po, kQuiet);
}

// Run the server and players until `done` or the timeout; false on timeout.
template <class Done>
bool runUntil(MatchServer& server, std::vector<NetPlayer*> players, double seconds, Done done) {
  const double until = now() + seconds;
  while (now() < until) {
    server.update(now());
    for (NetPlayer* p : players) p->update(now());
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
  return false;
}

ENetAddress local(uint16_t port) { return net::parseAddress("127.0.0.1", port); }

}  // namespace

TEST_CASE("a networked match on loopback plays to the end like the same match played locally", "[net][match]") {
  const NetMatchSetup setup = shortMatch("perfect");
  const NetMatchReport r = runNetMatch(setup, kQuiet);
  checkMatch(setup, r);
  // On a clean link (almost) every action arrives in time: the countdown fills the queues.
  CHECK(r.server.missingInputs[0] <= 8);
  CHECK(r.server.missingInputs[1] <= 8);
}

TEST_CASE("matches complete and converge over impaired links", "[net][match][link]") {
  for (const char* link : {"wan", "bad", "stress"}) {
    const NetMatchSetup setup = shortMatch(link);
    const NetMatchReport r = runNetMatch(setup, kQuiet);
    checkMatch(setup, r);
    CHECK(r.link.dropped > 0);
    if (std::string(link) != "wan") CHECK(r.link.duplicated > 0);
  }
}

TEST_CASE("peers with another protocol, game version or content are refused with the reason", "[net]") {
  Server s;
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
    p->connect(local(s.server->port()), now());
    REQUIRE(runUntil(*s.server, {p.get()}, 5, [&] { return p->status() == NetPlayer::Status::Refused; }));
    CHECK(p->refusal() == c.reason);
    CHECK_FALSE(p->refusalText().empty());
  }
  CHECK(s.server->playersConnected() == 0);
}

TEST_CASE("a third player becomes a spectator, or is refused when the seats are full", "[net]") {
  ServerOptions o;
  o.maxSpectators = 1;
  Server s(o);
  NetPlayerOptions po;
  po.autoReady = false;
  auto a = makePlayer(po), b = makePlayer(po), c = makePlayer(po), d = makePlayer(po);
  std::vector<NetPlayer*> all{a.get(), b.get(), c.get(), d.get()};
  for (NetPlayer* p : all) {
    p->connect(local(s.server->port()), now());
    runUntil(*s.server, all, 5, [&] { return p->welcome().has_value() || p->status() == NetPlayer::Status::Refused; });
  }
  CHECK(a->slot() == 0);
  CHECK(b->slot() == 1);
  CHECK(c->status() == NetPlayer::Status::Spectating);
  CHECK(d->status() == NetPlayer::Status::Refused);
  CHECK(d->refusal() == net::Reason::MatchFull);
}

TEST_CASE("a player who drops out mid-match takes the slot back with its token", "[net]") {
  Server s;
  auto red = makePlayer(), blue = makePlayer();
  red->connect(local(s.server->port()), now());
  REQUIRE(runUntil(*s.server, {red.get()}, 5, [&] { return red->slot() == 0; }));
  blue->connect(local(s.server->port()), now());
  REQUIRE(runUntil(*s.server, {red.get(), blue.get()}, 5, [&] { return s.server->core().tickCount() > 20; }));
  const uint64_t token = red->token();
  red->disconnect();
  REQUIRE(runUntil(*s.server, {blue.get()}, 5, [&] { return s.server->playersConnected() == 1; }));
  NetPlayerOptions back;
  back.reconnectToken = token;
  auto again = makePlayer(back);
  again->connect(local(s.server->port()), now());
  REQUIRE(runUntil(*s.server, {again.get(), blue.get()}, 5,
                   [&] { return again->status() == NetPlayer::Status::Playing; }));
  CHECK(again->slot() == 0);
  REQUIRE(runUntil(*s.server, {again.get(), blue.get()}, 30, [&] { return !s.server->results().empty(); }));
  CHECK_FALSE(s.server->results()[0].forfeit);
  CHECK(s.server->results()[0].ticks == 150);
}

TEST_CASE("a player who does not come back within the grace period forfeits", "[net]") {
  ServerOptions o;
  o.reconnectGrace = 0.5;
  Server s(o);
  auto red = makePlayer(), blue = makePlayer();
  red->connect(local(s.server->port()), now());
  REQUIRE(runUntil(*s.server, {red.get()}, 5, [&] { return red->slot() == 0; }));
  blue->connect(local(s.server->port()), now());
  REQUIRE(runUntil(*s.server, {red.get(), blue.get()}, 5, [&] { return s.server->core().tickCount() > 10; }));
  red->disconnect();
  REQUIRE(runUntil(*s.server, {blue.get()}, 5, [&] { return !s.server->results().empty(); }));
  CHECK(s.server->results()[0].forfeit);
  CHECK(s.server->results()[0].winner == 1);
  REQUIRE(runUntil(*s.server, {blue.get()}, 5, [&] { return blue->matchOver().has_value(); }));
  CHECK(blue->matchOver()->forfeit);
}
