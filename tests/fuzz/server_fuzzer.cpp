// The match server as an attacker sees it: up to four peers over the simulated network
// (two hosts), each connecting, leaving, saying valid handshakes or arbitrary bytes, in
// any order and timing the input spells. The server must stay within its bounds.
//
// Input: a sequence of operations, each one byte (peer = bits 0-1, op = bits 2-4) and
// its operands:
//   0 connect   1 close      2 Hello (byte: role, name length)
//   3 Answer echoing the newest challenge        4 Ready (byte)
//   5 raw packet (byte: channel, byte: length, bytes)  6 advance time (byte: ms x 4)
//   7 a valid Input for the next ticks (byte: first tick offset)
#include <memory>
#include <optional>
#include <vector>

#include "fuzz_support.h"
#include "game/content.h"
#include "game/net/match_server.h"
#include "net/sim_transport.h"

namespace {

using namespace sparring;

struct Peer {
  std::unique_ptr<net::ClientTransport> link;
  std::optional<net::Challenge> challenge;
};

const Content& content() {
  static const Content c = [] {
    Content c = loadContent();
    c.rules.rounds = 1;
    c.rules.roundSeconds = 5;
    return c;
  }();
  return c;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const net::Shape& shape = fuzz::ringShape();
  net::SimNetwork network(net::linkProfile("perfect"), 1);
  ServerOptions o;
  o.maxSpectators = 2;
  o.maxPeersPerHost = 3;
  o.countdown = 0.1;
  MatchServer server(content(), o, [](const std::string&) {}, network.listen());
  Peer peers[4];
  for (int i = 0; i < 4; ++i) peers[i].link = network.client(net::kDefaultPort, i < 2 ? "10.0.0.1" : "10.0.0.2");
  double now = 0;
  size_t at = 0;
  auto next = [&]() -> uint8_t { return at < size ? data[at++] : 0; };
  auto pump = [&](double seconds) {
    for (const double until = now + seconds; now < until;) {
      now += 1e-3;
      server.update(now);
      for (Peer& p : peers) {
        net::TransportEvent e;
        while (p.link->isOpen() && p.link->poll(now, e))
          if (e.type == net::TransportEvent::Type::Receive)
            if (auto m = net::decode(e.bytes, shape); m && std::holds_alternative<net::Challenge>(*m))
              p.challenge = std::get<net::Challenge>(*m);
      }
    }
  };
  for (int ops = 0; at < size && ops < 256; ++ops) {
    const uint8_t op = next();
    Peer& p = peers[op & 3];
    const auto say = [&](net::Channel ch, const net::Message& m) {
      if (p.link->isOpen()) p.link->sendMessage(p.link->server(), ch, m, shape);
    };
    switch ((op >> 2) & 7) {
      case 0: p.link->open(now); p.challenge.reset(); break;
      case 1: p.link->close(); break;
      case 2: {
        net::Hello h;
        h.gameVersion = gameVersion();
        h.contentHash = content().hash;
        const uint8_t b = next();
        h.role = (b & 1) ? net::Role::Spectator : net::Role::Player;
        h.name = std::string(b >> 3, 'a');
        say(net::kControlChannel, h);
        break;
      }
      case 3:
        if (p.challenge) say(net::kControlChannel, net::Answer{p.challenge->serverNonce, {}});
        break;
      case 4: say(net::kControlChannel, net::Ready{(next() & 1) != 0}); break;
      case 5: {
        const uint8_t channel = next() % net::kChannelCount;
        const size_t wanted = next();  // read first: `at` moves past it
        const size_t n = std::min(wanted, size - std::min(size, at));
        if (p.link->isOpen()) p.link->send(p.link->server(), static_cast<net::Channel>(channel), std::span(data + at, n));
        at += n;
        break;
      }
      case 6: pump(next() * 4e-3); break;
      case 7: {
        net::Input in;
        in.firstTick = server.core().tickCount() + next() % 8;
        in.actions.assign(2, std::vector<double>(static_cast<size_t>(shape.dofs[0]), 0.1));
        say(net::kInputChannel, in);
        break;
      }
    }
    pump(2e-3);
    if (server.playersConnected() > 2 || server.spectators() > o.maxSpectators) std::abort();
  }
  pump(0.5);
  if (server.playersConnected() > 2 || server.spectators() > o.maxSpectators) std::abort();
  return 0;
}
