// A client (NetPlayer) as a hostile server sees it: over the simulated network, the
// server answers the client's Hello with any sequence of messages the input spells,
// well-formed or not, at any timing. The client must never crash, throw or hang, and
// must keep its bounds (one challenge an attempt, bounded samples).
//
// Input: a sequence of operations, each one byte (op = bits 0-3, bits 4-7 its argument)
// and its operands:
//   0 Challenge (open; arg bit 0: echo nothing useful, a fresh nonce each time)
//   1 Welcome (arg: slot -1, 0 or 1; byte: tick rate, 30 unless bit 7)
//   2 LobbyStatus (arg: phase and ready bits)
//   3 Snapshot of a real match (byte, byte: tick; arg: match number, plans on bit 3)
//   4 MatchOver (arg: forfeit)            5 Refuse (arg: reason)
//   6 raw packet (byte: length, bytes; arg: channel)
//   7 advance time (byte: ms x 2)         8 Confirm (a tag of the input's bytes)
//   9 the server closes the link          10 Snapshot with the plan ticks the input gives
//   11 Challenge of a private server (the client has no password: it must refuse)
#include <memory>
#include <optional>
#include <vector>

#include "fuzz_support.h"
#include "game/content.h"
#include "game/net/net_player.h"
#include "net/sim_transport.h"

namespace {

using namespace sparring;

const Content& content() {
  static const Content c = [] {
    Content c = loadContent();
    c.controller.evaluationsPerTick = 2;  // the client plans once a tick it plays: keep it cheap
    c.controller.population = 2;
    c.controller.horizon = 0.1;
    c.controller.deadlineSeconds = 0;
    return c;
  }();
  return c;
}

// A few ticks of a real match, for snapshots whose states restore.
const std::vector<WorldState>& matchStates() {
  static const std::vector<WorldState> states = [] {
    MatchCore sim(content().scene, content().rules, Quantization::On);
    std::vector<double> a(static_cast<size_t>(sim.world().dofCount(0)), 0.3);
    std::vector<WorldState> out;
    for (int t = 0; t < 4; ++t) {
      sim.tick(a, a);
      out.push_back(sim.state());
    }
    return out;
  }();
  return states;
}

net::PlanWire plan(const net::Shape& shape, int side, uint32_t tick) {
  net::PlanWire p;
  p.present = true;
  p.tick = tick;
  p.knotTicks = 6;
  const size_t dofs = static_cast<size_t>(shape.dofs[side]);
  p.previous.assign(dofs, 0.1);
  p.origin.assign(dofs, 0.2);
  p.knots.assign(3 * dofs, 0.3);
  return p;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const net::Shape& shape = fuzz::ringShape();
  net::SimNetwork network(net::linkProfile("perfect"), 1);
  auto server = network.listen();
  NetPlayerOptions po;
  po.reconnectSeconds = 2;
  po.connectSeconds = 2;
  NetPlayer player(content(), po, [](const std::string&) {});
  double now = 0;
  player.connect(network.client(), now);
  net::PeerId peer = 0;
  bool tookWelcome = false;
  size_t at = 0;
  auto next = [&]() -> uint8_t { return at < size ? data[at++] : 0; };
  auto pump = [&](double seconds) {
    for (const double until = now + seconds; now < until;) {
      now += 1e-3;
      net::TransportEvent e;
      while (server->poll(now, e))
        if (e.type == net::TransportEvent::Type::Connect) peer = e.peer;
      player.update(now);
      tookWelcome = tookWelcome || player.welcome().has_value();
    }
  };
  auto say = [&](net::Channel ch, const net::Message& m) {
    if (peer) server->sendMessage(peer, ch, m, shape);
  };
  pump(0.01);
  for (int ops = 0; at < size && ops < 256; ++ops) {
    const uint8_t op = next();
    const int arg = op >> 4;
    switch (op & 15) {
      case 0: {
        net::Challenge c;
        c.serverNonce[0] = static_cast<uint8_t>(arg);
        say(net::kControlChannel, c);
        break;
      }
      case 1: {
        const uint8_t hz = next();
        say(net::kControlChannel, net::Welcome{arg % 3 - 1, 7, static_cast<uint16_t>(hz & 0x80 ? hz & 0x7f : 30), 1.0,
                                               static_cast<uint16_t>(arg), "fuzz"});
        break;
      }
      case 2: {
        net::LobbyStatus l;
        l.phase = static_cast<net::Phase>(arg % 3);
        for (int c = 0; c < 2; ++c) l.occupied[c] = l.connected[c] = true, l.ready[c] = (arg >> (2 + c)) & 1;
        say(net::kControlChannel, l);
        break;
      }
      case 3:
      case 10: {
        const uint32_t tick = next() | next() << 8;
        net::Snapshot s;
        s.match = static_cast<uint16_t>(arg & 7);
        s.tick = tick;
        s.phase = net::Phase::Running;
        s.state = matchStates()[tick % matchStates().size()];
        if ((op & 15) == 10 || (arg & 8)) {
          const uint32_t planTick = (op & 15) == 10 ? next() << 16 | next() << 8 | next() : tick;
          s.plans[0] = plan(shape, 0, planTick);
          s.plans[1] = plan(shape, 1, planTick);
        }
        s.newestInput[0] = s.newestInput[1] = tick;
        say(net::kSnapshotChannel, s);
        break;
      }
      case 4: {
        net::MatchOver o;
        o.forfeit = arg & 1;
        o.text = "over";
        say(net::kControlChannel, o);
        break;
      }
      case 5: say(net::kControlChannel, net::Refuse{static_cast<net::Reason>(arg % static_cast<int>(net::Reason::Count)), "no"}); break;
      case 6: {
        const size_t wanted = next();
        const size_t n = std::min(wanted, size - std::min(size, at));
        if (peer) server->send(peer, static_cast<net::Channel>(arg % net::kChannelCount), std::span(data + at, n));
        at += n;
        break;
      }
      case 7: pump(next() * 2e-3); break;
      case 8: {
        net::Confirm k;
        for (size_t i = 0; i < k.tag.size(); ++i) k.tag[i] = next();
        say(net::kControlChannel, k);
        break;
      }
      case 9:
        if (peer) server->disconnect(peer, 0, net::Transport::Close::Now);
        peer = 0;
        break;
      case 11: {
        net::Challenge c;
        c.password = true;
        for (size_t i = 0; i < c.share.size(); ++i) c.share[i] = next();
        say(net::kControlChannel, c);
        break;
      }
      default: break;
    }
    pump(2e-3);
  }
  pump(0.05);
  if (tookWelcome) fuzz::accepted();  // it joined the server at some point
  const NetPlayerStats& st = player.stats();
  if (st.predictionError.size() > NetPlayerStats::kMaxSamples || st.planSeconds.size() > NetPlayerStats::kMaxSamples) std::abort();
  return 0;
}
