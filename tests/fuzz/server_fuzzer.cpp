// The match server as an attacker sees it: up to four peers over the simulated network
// (two hosts), each connecting, leaving, saying valid handshakes or arbitrary bytes, in
// any order and timing the input spells. The server must stay within its bounds.
//
// Input: the first byte sets the server up (bit 0: private, with a password; bit 1: a
// ban file that lists the second host; bit 2: at most one connection a host, else
// three). Then a sequence of operations, each one byte (peer = bits 0-1, op = bits 2-5)
// and its operands:
//   0 connect   1 close      2 Hello (byte: role, name length, reconnect token)
//   3 Answer to the newest challenge (byte: the right password, a wrong one, a share
//     that is no group element, or none)
//   4 Ready (byte)           5 raw packet (byte: channel, byte: length, bytes)
//   6 advance time (byte: ms x 4)
//   7 a valid Input for the next ticks (byte: first tick offset)
//   8 an Input with a plan and a command (bytes: tick offset, plan tick, command type
//     and hand, knot value)
//   9 the ban file changes (byte: whom it lists) and the server re-reads it
#include <sys/mman.h>
#include <unistd.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "fuzz_support.h"
#include "game/content.h"
#include "game/net/match_server.h"
#include "net/join_password.h"
#include "net/sim_transport.h"

namespace {

using namespace sparring;

constexpr const char* kHosts[2] = {"10.0.0.1", "10.0.0.2"};

struct Peer {
  std::unique_ptr<net::ClientTransport> link;
  std::optional<net::Challenge> challenge;
  net::Nonce clientNonce{};
  std::string name;
  uint64_t token = 0;  // from the newest Welcome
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

// One salt for every run: Argon2id is too slow to derive a key per input.
const net::JoinSecret& secret() {
  static const net::JoinSecret s = net::JoinSecret::derive("fuzz password");
  return s;
}
const net::PasswordKey& wrongKey() {
  static const net::PasswordKey k = net::passwordKey("fuzz passwore", secret().salt);
  return k;
}

// A ban file in memory whose contents the input rewrites.
class BanFile {
 public:
  BanFile() : fd_(memfd_create("fuzz-bans", MFD_CLOEXEC)) {}
  ~BanFile() { ::close(fd_); }
  void write(const std::string& text) {
    if (ftruncate(fd_, 0) != 0 || pwrite(fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size())) std::abort();
  }
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const net::Shape& shape = fuzz::ringShape();
  size_t at = 0;
  auto next = [&]() -> uint8_t { return at < size ? data[at++] : 0; };
  const uint8_t setup = next();
  net::SimNetwork network(net::linkProfile("perfect"), 1);
  ServerOptions o;
  o.maxSpectators = 2;
  o.maxPeersPerHost = setup & 4 ? 1 : 3;
  o.countdown = 0.1;
  o.lobbyTimeout = 2;
  o.reconnectGrace = 1;
  if (setup & 1) o.joinSecret = secret();
  BanFile bans;
  bans.write(setup & 2 ? std::string(kHosts[1]) + "\n" : "# none\n");
  o.banFile = bans.path();
  MatchServer server(content(), o, [](const std::string&) {}, network.listen());
  Peer peers[4];
  for (int i = 0; i < 4; ++i) {
    peers[i].link = network.client(net::kDefaultPort, kHosts[i / 2]);
    peers[i].name = "p" + std::to_string(i);
  }
  double now = 0;
  bool joined = false;
  auto pump = [&](double seconds) {
    for (const double until = now + seconds; now < until;) {
      now += 1e-3;
      server.update(now);
      for (Peer& p : peers) {
        net::TransportEvent e;
        while (p.link->isOpen() && p.link->poll(now, e)) {
          if (e.type != net::TransportEvent::Type::Receive) continue;
          auto m = net::decode(e.bytes, shape);
          if (!m) continue;
          if (auto* c = std::get_if<net::Challenge>(&*m)) p.challenge = *c;
          if (auto* w = std::get_if<net::Welcome>(&*m)) p.token = w->token, joined = true;
        }
      }
    }
  };
  for (int ops = 0; at < size && ops < 256; ++ops) {
    const uint8_t op = next();
    Peer& p = peers[op & 3];
    const auto say = [&](net::Channel ch, const net::Message& m) {
      if (p.link->isOpen()) p.link->sendMessage(p.link->server(), ch, m, shape);
    };
    switch ((op >> 2) & 15) {
      case 0: p.link->open(now); p.challenge.reset(); break;
      case 1: p.link->close(); break;
      case 2: {
        net::Hello h;
        h.gameVersion = gameVersion();
        h.contentHash = content().hash;
        const uint8_t b = next();
        h.role = (b & 1) ? net::Role::Spectator : net::Role::Player;
        h.reconnectToken = (b & 2) ? p.token : 0;
        h.name = p.name + std::string(b >> 3, 'a');
        h.clientNonce[0] = b;
        p.clientNonce = h.clientNonce;
        say(net::kControlChannel, h);
        p.name = h.name.substr(0, net::kMaxNameLength);
        break;
      }
      case 3: {
        if (!p.challenge) break;
        net::Answer a{p.challenge->serverNonce, {}, {}};
        const uint8_t how = next() % 4;
        if (p.challenge->password && how < 2) {
          net::JoinPake pake(net::JoinPake::Side::Client, how == 0 ? secret().key : wrongKey(), p.clientNonce,
                             p.challenge->serverNonce, p.name);
          if (pake.receive(p.challenge->share)) a.share = pake.share(), a.tag = pake.tag();
        } else if (how == 2) {
          a.share.fill(0xee);
        }
        say(net::kControlChannel, a);
        break;
      }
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
      case 7:
      case 8: {
        net::Input in;
        in.firstTick = server.core().tickCount() + next() % 8;
        in.actions.assign(2, std::vector<double>(static_cast<size_t>(shape.dofs[0]), 0.1));
        if (((op >> 2) & 15) == 8) {
          const size_t dofs = static_cast<size_t>(shape.dofs[0]);
          in.plan.present = true;
          in.plan.tick = in.firstTick + next();
          const uint8_t c = next();
          in.command.type = c & 3;
          in.command.hand = (c >> 2) & 1;
          in.command.targetBone = (c >> 3) & 1 ? static_cast<int32_t>(c >> 4) : -1;
          in.command.point[0] = c * 97;
          const double v = (next() - 128) / 64.0;
          in.plan.previous.assign(dofs, v);
          in.plan.origin.assign(dofs, -v);
          in.plan.knots.assign(3 * dofs, v);
        }
        say(net::kInputChannel, in);
        break;
      }
      case 9:
        bans.write(next() & 1 ? std::string(kHosts[0]) + "\n" + kHosts[1] + "\n" : "garbage\n");
        server.reloadBans();
        break;
      default: break;
    }
    pump(2e-3);
    if (server.playersConnected() > 2 || server.spectators() > o.maxSpectators) std::abort();
  }
  pump(0.5);
  if (server.playersConnected() > 2 || server.spectators() > o.maxSpectators) std::abort();
  if (joined) fuzz::accepted();  // some peer got in
  return 0;
}
