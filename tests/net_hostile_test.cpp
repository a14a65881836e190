// The server under hostile input: junk connects, silent peers, garbage datagrams,
// malformed and out-of-place packets, floods. It must count and drop them, keep
// serving, and let a real player in.
#include <catch2/catch.hpp>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <unistd.h>
#include <optional>
#include <random>
#include <thread>

#include "controllers/boxer_settings.h"
#include "game/net/match_server.h"
#include "game/net/net_player.h"
#include "net/enet_host.h"
#include "net/host_log_limiter.h"
#include "net_test_support.h"

using namespace sparring;

namespace {

using test::kQuiet;
using test::now;

struct Setup {
  Content content = loadContent();
  uint64_t hash = content.hash;
  std::unique_ptr<MatchServer> server;
  explicit Setup(ServerOptions o = {}, LogSink log = kQuiet) {
    o.port = 0;
    server = std::make_unique<MatchServer>(content, o, log);
  }
  ENetAddress address() const { return net::parseAddress("127.0.0.1", server->port()); }
  std::string url() const { return "127.0.0.1:" + std::to_string(server->port()); }
  net::Shape shape() const { return server->core().shape(); }
  std::unique_ptr<NetPlayer> player() const {
    Content mine = content;
    mine.controller.evaluationsPerTick = 4;
    NetPlayerOptions po;
    po.autoReady = false;
    return std::make_unique<NetPlayer>(mine, po, kQuiet);
  }
};

// An ENet connection we drive by hand, to send whatever we like.
struct RawPeer {
  net::HostPtr host = net::createClientHost();
  ENetPeer* peer = nullptr;
  bool connected = false;
  net::Shape shape;
  std::optional<net::Challenge> challenge;
  RawPeer(const ENetAddress& a, net::Shape s = {}) : shape(s) { peer = enet_host_connect(host.get(), &a, net::kChannelCount, 0); }
  void service() {
    ENetEvent e;
    while (enet_host_service(host.get(), &e, 0) > 0) {
      if (e.type == ENET_EVENT_TYPE_CONNECT) connected = true;
      if (e.type == ENET_EVENT_TYPE_DISCONNECT) connected = false;
      if (e.type == ENET_EVENT_TYPE_RECEIVE) {
        auto m = net::decode(std::span<const uint8_t>(e.packet->data, e.packet->dataLength), shape);
        if (m && std::holds_alternative<net::Challenge>(*m)) challenge = std::get<net::Challenge>(*m);
        enet_packet_destroy(e.packet);
      }
    }
  }
  void sendBytes(const std::vector<uint8_t>& b, uint8_t channel, bool reliable = true) {
    ENetPacket* p = enet_packet_create(b.data(), b.size(), reliable ? ENET_PACKET_FLAG_RELIABLE : 0);
    if (enet_peer_send(peer, channel, p) != 0) enet_packet_destroy(p);
  }
  // The open server's Answer to the challenge received (its nonce echoed).
  void answer() {
    net::Answer a;
    a.serverNonce = challenge->serverNonce;
    sendBytes(net::encode(a, shape), net::kControlChannel);
  }
};

// A client host on another loopback address: an attacker that is not the players' host.
net::HostPtr hostOn(const char* ip, size_t peers) {
  net::ensureEnet();
  ENetAddress bind;
  if (enet_address_set_host(&bind, ip) != 0) return nullptr;
  bind.port = 0;
  net::HostPtr h(enet_host_create(&bind, peers, net::kChannelCount, 0, 0));
  if (h) h->checksum = enet_crc32;  // as every Sparring host, or the server drops its packets unread
  return h;
}

template <class Done>
bool pump(MatchServer& server, std::vector<RawPeer*> raws, std::vector<NetPlayer*> players, double seconds, Done done,
          std::function<void()> extra = {}) {
  const double until = now() + seconds;
  while (now() < until) {
    server.update(now());
    for (RawPeer* r : raws) r->service();
    for (NetPlayer* p : players) p->update(now());
    if (extra) extra();
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::microseconds(300));
  }
  return false;
}

}  // namespace

TEST_CASE("a real player gets in within 3 s through junk connects and garbage datagrams", "[net][udp][flood]") {
  ServerOptions o;
  o.maxPeersPerHost = 64;  // the junk stands for many hosts here, all of them 127.0.0.1
  o.handshakeTimeout = 2;
  Setup s(o);
  // Half-open connects: a CONNECT is sent, the host is never serviced again.
  std::vector<net::HostPtr> halfOpen;
  for (int i = 0; i < 40; ++i) {
    halfOpen.push_back(net::createClientHost());
    const ENetAddress a = s.address();
    enet_host_connect(halfOpen.back().get(), &a, net::kChannelCount, 0);
    enet_host_flush(halfOpen.back().get());
  }
  // Connected at the ENet level, silent in the game handshake.
  std::vector<std::unique_ptr<RawPeer>> silent;
  std::vector<RawPeer*> raws;
  for (int i = 0; i < 10; ++i) raws.push_back(silent.emplace_back(std::make_unique<RawPeer>(s.address())).get());
  // Garbage datagrams straight at the port.
  ENetSocket junk = enet_socket_create(ENET_SOCKET_TYPE_DATAGRAM);
  std::mt19937_64 rng(9);
  long garbage = 0;
  auto blast = [&] {
    uint8_t bytes[600];
    for (int k = 0; k < 50; ++k, ++garbage) {
      const size_t n = 1 + rng() % sizeof bytes;
      for (size_t i = 0; i < n; ++i) bytes[i] = static_cast<uint8_t>(rng());
      ENetBuffer b{bytes, n};
      const ENetAddress a = s.address();
      enet_socket_send(junk, &a, &b, 1);
    }
  };
  pump(*s.server, raws, {}, 0.3, [] { return false; }, blast);

  auto p = s.player();
  const double t0 = now();
  p->connect(s.url(), t0);
  REQUIRE(pump(*s.server, raws, {p.get()}, 3.0, [&] { return p->status() == NetPlayer::Status::Lobby; }, blast));
  const double joined = now() - t0;
  INFO("joined after " << joined << " s, " << garbage << " garbage datagrams");
  CHECK(joined < 3.0);
  // The silent ones are dropped once the handshake timeout passes.
  pump(*s.server, raws, {p.get()}, 2.5, [&] { return s.server->connectionStats().handshakeTimeouts >= 10; }, blast);
  CHECK(s.server->connectionStats().handshakeTimeouts >= 10);
  CHECK(p->status() == NetPlayer::Status::Lobby);
  enet_socket_destroy(junk);
}

TEST_CASE("half-open connects that fill every slot are cleared after the handshake timeout", "[net][udp][flood]") {
  ServerOptions o;
  o.handshakeTimeout = 2;
  o.maxPeersPerHost = 200;  // the connects stand for many hosts here, all of them 127.0.0.1
  Setup s(o);
  std::vector<net::HostPtr> halfOpen;
  for (int i = 0; i < 120; ++i) {  // more than the server has peer slots
    halfOpen.push_back(net::createClientHost());
    const ENetAddress a = s.address();
    enet_host_connect(halfOpen.back().get(), &a, net::kChannelCount, 0);
    enet_host_flush(halfOpen.back().get());
  }
  pump(*s.server, {}, {}, 0.2, [] { return false; });
  auto p = s.player();
  const double t0 = now();
  p->connect(s.url(), t0);
  // ENet ignores a CONNECT while no slot is free; the server frees the stale ones at 2 s
  // and the player's retransmitted CONNECT gets in.
  REQUIRE(pump(*s.server, {}, {p.get()}, 8.0, [&] { return p->status() == NetPlayer::Status::Lobby; }));
  INFO("joined after " << now() - t0 << " s");
  CHECK(s.server->connectionStats().halfOpenDropped > 50);
}

TEST_CASE("malformed, out-of-place and replayed packets are dropped and counted", "[net][udp][hostile]") {
  ServerOptions o;
  o.recordTicks = true;
  Setup s(o);
  auto red = s.player();
  red->connect(s.url(), now());
  REQUIRE(pump(*s.server, {}, {red.get()}, 5, [&] { return red->slot() == 0; }));
  RawPeer evil(s.address(), s.shape());
  REQUIRE(pump(*s.server, {&evil}, {red.get()}, 5, [&] { return evil.connected; }));
  net::Hello hello;
  hello.gameVersion = gameVersion();
  hello.contentHash = s.hash;
  hello.name = "mallory";
  evil.sendBytes(net::encode(hello, s.shape()), net::kControlChannel);
  REQUIRE(pump(*s.server, {&evil}, {red.get()}, 2, [&] { return evil.challenge.has_value(); }));
  evil.answer();
  pump(*s.server, {&evil}, {red.get()}, 0.5, [] { return false; });
  REQUIRE(s.server->playersConnected() == 2);
  evil.sendBytes(net::encode(net::Ready{true}, s.shape()), net::kControlChannel);
  red->setReady(true);
  REQUIRE(pump(*s.server, {&evil}, {red.get()}, 5, [&] { return s.server->phase() == net::Phase::Running; }));

  std::mt19937_64 rng(4);
  net::Input input;
  input.firstTick = 0;
  input.actions.assign(2, std::vector<double>(s.shape().dofs[0], 0.1));
  const auto valid = net::encode(input, s.shape());
  net::Input future = input;
  future.firstTick = 1000000;
  for (int i = 0; i < 30; ++i) {
    std::vector<uint8_t> noise(1 + rng() % 300);
    for (auto& b : noise) b = static_cast<uint8_t>(rng());
    noise[0] = static_cast<uint8_t>(1 + rng() % 8);  // a real type byte, then junk
    evil.sendBytes(noise, net::kInputChannel, false);
    evil.sendBytes(net::encode(future, s.shape()), net::kInputChannel, false);
    evil.sendBytes(valid, net::kInputChannel, false);                        // replayed over and over
    evil.sendBytes(net::encode(net::Welcome{}, s.shape()), net::kControlChannel);  // a server's message
  }
  const long ticksBefore = s.server->stats().ticks;
  pump(*s.server, {&evil}, {red.get()}, 2.0, [] { return false; });  // past the 1 s countdown
  const ServerStats& st = s.server->stats();
  CHECK(s.server->connectionStats().malformed >= 25);
  CHECK(st.inputsFuture == 30);
  CHECK(st.unexpected == 30);
  CHECK(st.ticks > ticksBefore + 5);  // still ticking
  CHECK(s.server->playersConnected() == 2);
  // The replays: the first copy stands, the 29 others are counted, none is applied again.
  CHECK(st.inputsDuplicate == 29);
  CHECK(st.inputsConflicting == 0);
  const int evilSlot = 1 - red->slot();
  const auto& applied = s.server->applied();
  REQUIRE(applied.size() > 5);
  const auto decoded = net::decode(valid, s.shape());
  REQUIRE(decoded);
  const auto& arrived = std::get<net::Input>(*decoded).actions;  // as the wire carries them
  for (const AppliedTick& a : applied) {
    INFO("tick " << a.tick);
    CHECK(a.own[evilSlot] == (a.tick <= 1));  // the input covered ticks 0 and 1, and only those
    if (a.tick <= 1) CHECK(a.targets[evilSlot] == arrived[a.tick]);
  }
}

TEST_CASE("a peer that floods is rate limited and then dropped", "[net][udp][hostile]") {
  ServerOptions o;
  o.packetsPerSecond = 100;
  Setup s(o);
  RawPeer evil(s.address(), s.shape());
  REQUIRE(pump(*s.server, {&evil}, {}, 5, [&] { return evil.connected; }));
  net::Hello hello;
  hello.gameVersion = gameVersion();
  hello.contentHash = s.hash;
  hello.role = net::Role::Spectator;
  evil.sendBytes(net::encode(hello, s.shape()), net::kControlChannel);
  REQUIRE(pump(*s.server, {&evil}, {}, 2, [&] { return evil.challenge.has_value(); }));
  evil.answer();
  pump(*s.server, {&evil}, {}, 0.3, [] { return false; });
  REQUIRE(s.server->spectators() == 1);
  for (int i = 0; i < 1000; ++i) {
    evil.sendBytes(net::encode(net::Ready{true}, s.shape()), net::kInputChannel, false);
    if (i % 50 == 0) evil.service();
  }
  REQUIRE(pump(*s.server, {&evil}, {}, 5, [&] { return s.server->connectionStats().kicked > 0; }));
  CHECK(s.server->connectionStats().rateLimited > 500);
  CHECK(s.server->spectators() == 0);
}

TEST_CASE("a banned address is refused at connect and a reloaded list takes effect", "[net][udp][ban]") {
  const auto dir = std::filesystem::temp_directory_path() / ("sparring-ban-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string bans = (dir / "bans.txt").string();
  std::ofstream(bans) << "# troublemakers\n192.0.2.7\n127.0.0.1  # this machine, for the test\n";
  ServerOptions o;
  o.banFile = bans;
  Setup s(o);
  auto banned = s.player();
  banned->connect(s.url(), now());
  REQUIRE(pump(*s.server, {}, {banned.get()}, 3.0, [&] { return banned->status() == NetPlayer::Status::Refused; }));
  CHECK(banned->refusal() == net::Reason::Banned);
  CHECK(s.server->connectionStats().banned == 1);

  std::ofstream(bans) << "192.0.2.7\n";  // 127.0.0.1 forgiven
  CHECK(s.server->reloadBans());
  auto forgiven = s.player();
  forgiven->connect(s.url(), now());
  REQUIRE(pump(*s.server, {}, {forgiven.get()}, 3.0, [&] { return forgiven->status() == NetPlayer::Status::Lobby; }));

  std::ofstream(bans) << "127.0.0.1\nnot-an-address\n";  // a broken edit keeps the old list
  CHECK_FALSE(s.server->reloadBans());
  pump(*s.server, {}, {forgiven.get()}, 0.3, [] { return false; });
  CHECK(forgiven->status() == NetPlayer::Status::Lobby);
  std::ofstream(bans) << "127.0.0.1\n";  // banning a connected player drops it
  CHECK(s.server->reloadBans());
  REQUIRE(pump(*s.server, {}, {forgiven.get()}, 3.0, [&] { return forgiven->status() != NetPlayer::Status::Lobby; }));

  std::ofstream(bans) << "10.0.0.1\n10.0.0.300\n";
  ServerOptions bad;
  bad.banFile = bans;
  CHECK_THROWS_WITH(Setup(bad), Catch::Contains("bans.txt:2") && Catch::Contains("not an IPv4 address"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("one socket sending bad Hellos at 50 per second cannot keep a player out of a match", "[net][udp][flood]") {
  // Refused peers that never acknowledge their Refuse used to keep their ENet slot for
  // ENet's disconnect timeout (4-12 s): at 50 a second the 74 slots filled within 2 s.
  std::vector<std::string> lines;
  Setup s({}, [&](const std::string& l) { lines.push_back(l); });
  net::HostPtr evil = hostOn("127.0.0.2", 256);
  REQUIRE(evil);
  net::Hello bad;
  bad.gameVersion = gameVersion();
  bad.contentHash = s.hash ^ 1;  // other content: refused at once
  bad.name = "mallory";
  const std::vector<uint8_t> badBytes = net::encode(bad, s.shape());
  long sent = 0, attempts = 0;
  double nextConnect = now();
  auto flood = [&] {
    // One host, many connections: each connects, says its bad Hello, and then never
    // answers again (no acknowledgement of the Refuse or the disconnect).
    if (now() >= nextConnect) {
      nextConnect += 1.0 / 50;
      const ENetAddress a = s.address();
      enet_host_connect(evil.get(), &a, net::kChannelCount, 0);
      ++attempts;
    }
    ENetEvent e;
    std::vector<ENetPeer*> greeted;
    while (enet_host_service(evil.get(), &e, 0) > 0) {
      if (e.type == ENET_EVENT_TYPE_CONNECT) {
        ENetPacket* p = enet_packet_create(badBytes.data(), badBytes.size(), ENET_PACKET_FLAG_RELIABLE);
        if (enet_peer_send(e.peer, net::kControlChannel, p) != 0) enet_packet_destroy(p);
        greeted.push_back(e.peer);
        ++sent;
      }
      if (e.type == ENET_EVENT_TYPE_RECEIVE) enet_packet_destroy(e.packet);
    }
    enet_host_flush(evil.get());
    // Then silence: the peers that said their Hello never acknowledge anything again.
    for (ENetPeer* p : greeted) enet_peer_reset(p);
  };
  pump(*s.server, {}, {}, 3.0, [] { return false; }, flood);  // past the point where the slots used to run out
  // The per-host cap holds the connections that wait out their close: the rest are ignored.
  INFO(attempts << " connects, " << sent << " bad Hellos sent");
  CHECK(attempts >= 140);
  CHECK(sent >= 20);
  auto red = s.player(), blue = s.player();
  red->connect(s.url(), now());
  blue->connect(s.url(), now());
  REQUIRE(pump(*s.server, {}, {red.get(), blue.get()}, 8, [&] { return red->slot() >= 0 && blue->slot() >= 0; }, flood));
  red->setReady(true);
  blue->setReady(true);
  REQUIRE(pump(*s.server, {}, {red.get(), blue.get()}, 5, [&] { return s.server->stats().ticks > 30; }, flood));
  CHECK(s.server->connectionStats().refused >= 20);
  // Every refusal was a line; at most a burst of them and a summary reach the log.
  const long aboutEvil = std::count_if(lines.begin(), lines.end(), [](const std::string& l) { return l.find("127.0.0.2") != std::string::npos; });
  INFO(aboutEvil << " lines about the flooding host");
  CHECK(aboutEvil <= 8);
}

TEST_CASE("a CONNECT flood at 400 a second from one host keeps no one out and no one from reconnecting", "[net][udp][flood]") {
  // Half-open ENet connects used to count against no per-host limit: from one socket
  // they took all the server's slots until ENet timed them out.
  ServerOptions o;
  o.handshakeTimeout = 2;
  Setup s(o);
  net::HostPtr evil = hostOn("127.0.0.2", 64);
  REQUIRE(evil);
  long connects = 0;
  const double floodFrom = now();
  auto flood = [&] {
    // A CONNECT, and never an answer to the server's verify: the peer is reset and
    // its slot reused for the next one.
    while (connects < 400 * (now() - floodFrom)) {
      ENetPeer* p = &evil->peers[connects % evil->peerCount];
      enet_peer_reset(p);
      const ENetAddress a = s.address();
      enet_host_connect(evil.get(), &a, net::kChannelCount, 0);
      enet_host_flush(evil.get());
      ++connects;
    }
  };
  Content fast = s.content;
  fast.controller.evaluationsPerTick = 4;
  auto red = std::make_unique<NetPlayer>(fast, NetPlayerOptions{}, kQuiet);
  red->connect(s.url(), now());
  REQUIRE(pump(*s.server, {}, {red.get()}, 3, [&] { return red->slot() == 0; }));
  pump(*s.server, {}, {red.get()}, 1.5, [] { return false; }, flood);
  // A new player joins during the flood, and the match starts.
  auto blue = std::make_unique<NetPlayer>(fast, NetPlayerOptions{}, kQuiet);
  const double t0 = now();
  blue->connect(s.url(), t0);
  REQUIRE(pump(*s.server, {}, {red.get(), blue.get()}, 6, [&] { return s.server->core().tickCount() > 15; }, flood));
  INFO("blue joined and played after " << now() - t0 << " s, " << connects << " CONNECTs");
  // Red's client dies and comes back with its token, through the flood, within the grace.
  const uint64_t token = red->token();
  red.reset();
  NetPlayerOptions back;
  back.reconnectToken = token;
  auto again = std::make_unique<NetPlayer>(fast, back, kQuiet);
  again->connect(s.url(), now());
  REQUIRE(pump(*s.server, {}, {again.get(), blue.get()}, 6, [&] { return again->status() == NetPlayer::Status::Playing; }, flood));
  CHECK(again->slot() == 0);
  CHECK(connects >= 1000);
  CHECK(s.server->results().empty());  // nobody forfeited
}

TEST_CASE("a CONNECT flood that fills every slot still lets a dropped player take its seat back", "[net][udp][flood]") {
  // Many hosts (one here, allowed as many: maxPeersPerHost) keep every connection slot
  // half-open. The last two are kept for connects that carry a seat's token.
  ServerOptions o;
  o.handshakeTimeout = 2;
  o.maxSpectators = 0;
  o.maxPeersPerHost = 200;
  Setup s(o);
  net::HostPtr evil = hostOn("127.0.0.2", 256);
  REQUIRE(evil);
  long connects = 0;
  const double floodFrom = now();
  auto flood = [&] {
    while (connects < 3000 * (now() - floodFrom)) {
      ENetPeer* p = &evil->peers[connects % evil->peerCount];
      enet_peer_reset(p);
      const ENetAddress a = s.address();
      enet_host_connect(evil.get(), &a, net::kChannelCount, 0);
      enet_host_flush(evil.get());
      ++connects;
    }
  };
  Content fast = s.content;
  fast.controller.evaluationsPerTick = 4;
  auto red = std::make_unique<NetPlayer>(fast, NetPlayerOptions{}, kQuiet);
  auto blue = std::make_unique<NetPlayer>(fast, NetPlayerOptions{}, kQuiet);
  red->connect(s.url(), now());
  blue->connect(s.url(), now());
  REQUIRE(pump(*s.server, {}, {red.get(), blue.get()}, 6, [&] { return s.server->core().tickCount() > 15; }));
  pump(*s.server, {}, {red.get(), blue.get()}, 1.5, [] { return false; }, flood);
  const long heldOffBefore = s.server->connectionStats().connectsHeldOff;
  CHECK(heldOffBefore > 0);  // the flood has every slot but the reserved ones
  // A newcomer without a token waits behind the flood...
  auto newcomer = std::make_unique<NetPlayer>(fast, NetPlayerOptions{}, kQuiet);
  newcomer->connect(s.url(), now());
  // ...while red's client dies and comes back with its token, within the grace.
  const uint64_t token = red->token();
  red.reset();
  NetPlayerOptions back;
  back.reconnectToken = token;
  auto again = std::make_unique<NetPlayer>(fast, back, kQuiet);
  const double t0 = now();
  again->connect(s.url(), t0);
  REQUIRE(pump(*s.server, {}, {again.get(), blue.get(), newcomer.get()}, 8,
               [&] { return again->status() == NetPlayer::Status::Playing; }, flood));
  CHECK(again->slot() == 0);
  CHECK(s.server->results().empty());  // nobody forfeited
  INFO(connects << " CONNECTs, " << s.server->connectionStats().connectsHeldOff << " held off; red back after "
                << now() - t0 << " s");
  CHECK(s.server->connectionStats().connectsHeldOff > heldOffBefore);
}

TEST_CASE("log lines about one host are rate-limited, and what was held back is summed up", "[net][hostile]") {
  std::vector<std::string> lines;
  net::HostLogLimiter limiter([&](const std::string& l) { lines.push_back(l); }, 5, 10);
  for (int i = 0; i < 1000; ++i) limiter.line("203.0.113.9", "refused 203.0.113.9:" + std::to_string(1000 + i) + ": junk", i * 1e-3);
  limiter.line("198.51.100.7", "refused 198.51.100.7:5000: junk", 1.0);  // another host is not held back
  CHECK(lines.size() == 6);
  CHECK(limiter.heldBack() == 995);
  limiter.sweep(5.0);
  CHECK(lines.size() == 6);  // not yet due
  limiter.sweep(10.5);
  REQUIRE(lines.size() == 7);
  CHECK_THAT(lines.back(), Catch::StartsWith("995 more line(s) about 203.0.113.9") && Catch::Contains("203.0.113.9:1999: junk"));
  limiter.line("203.0.113.9", "refused 203.0.113.9:7: again", 20.0);  // its bucket refilled
  CHECK(lines.back() == "refused 203.0.113.9:7: again");
}
