#pragma once
// One valid instance of every protocol message for the ring scene, for round-trip,
// truncation and corpus tests (and the fuzzer's seeds).
#include <vector>

#include "engine/world.h"
#include "game/match_core.h"
#include "net/messages.h"

namespace sparring::test {

inline net::PlanWire samplePlan(int dofs, uint32_t tick) {
  net::PlanWire p;
  p.present = true;
  p.tick = tick;
  p.knotTicks = 6;
  p.phase = 2;
  for (int d = 0; d < dofs; ++d) {
    p.previous.push_back(0.01 * d);
    p.origin.push_back(-0.02 * d);
  }
  for (int k = 0; k < 3 * dofs; ++k) p.knots.push_back(0.5 - 0.01 * k);
  return p;
}

inline std::vector<net::Message> sampleMessages(const MatchCore& sim) {
  const net::Shape& shape = sim.shape();
  std::vector<net::Message> m;
  net::Hello hello;
  hello.gameVersion = "0.1.0";
  hello.contentHash = 0x1234567890abcdefull;
  hello.name = "alice";
  hello.reconnectToken = 77;
  m.push_back(hello);
  net::Welcome w;
  w.slot = 1;
  w.token = 99;
  w.gameSpeed = 0.5;
  w.serverName = "ring";
  m.push_back(w);
  m.push_back(net::Refuse{net::Reason::GameMismatch, "this server runs Sparring 0.1.0, the client 0.0.9"});
  net::LobbyStatus l;
  l.occupied[0] = l.connected[0] = l.ready[0] = true;
  l.names[0] = "alice";
  l.spectators = 3;
  m.push_back(l);
  m.push_back(net::Ready{true});
  net::Input in;
  in.firstTick = 40;
  for (int i = 0; i < 4; ++i) in.actions.push_back(std::vector<double>(shape.dofs[0], 0.25 + 0.1 * i));
  in.plan = samplePlan(shape.dofs[0], 43);
  in.command = {2, 1, 4, {120, -40, 300}};  // a punch with the right hand at bone 4
  m.push_back(in);
  net::Snapshot s;
  s.match = 2;
  s.tick = sim.tickCount();
  s.status = sim.status();
  s.newestInput[0] = 12;
  s.inputSlack[1] = -3;
  s.plans[0] = samplePlan(shape.dofs[0], 10);
  s.plans[1] = samplePlan(shape.dofs[1], 11);
  s.commands[0] = {1, 0, -1, {4500, -3000, 13500}};  // moving the left hand to a point
  s.commands[1] = {3, 0, -1, {0, 0, 0}};
  s.state = sim.state();
  s.checksum = sim.checksum();
  m.push_back(s);
  net::MatchOver o;
  o.status = sim.status();
  o.forfeit = true;
  o.text = "blue wins by forfeit";
  m.push_back(o);
  net::Challenge c;
  for (size_t i = 0; i < c.serverNonce.size(); ++i) c.serverNonce[i] = static_cast<uint8_t>(3 * i + 5);
  c.password = true;
  for (size_t i = 0; i < c.salt.size(); ++i) c.salt[i] = static_cast<uint8_t>(11 * i);
  for (size_t i = 0; i < c.share.size(); ++i) c.share[i] = static_cast<uint8_t>(13 * i + 2);
  m.push_back(c);
  net::Answer a;
  a.serverNonce = c.serverNonce;
  for (size_t i = 0; i < a.share.size(); ++i) a.share[i] = static_cast<uint8_t>(7 * i + 1);
  for (size_t i = 0; i < a.tag.size(); ++i) a.tag[i] = static_cast<uint8_t>(5 * i + 3);
  m.push_back(a);
  net::Confirm k;
  for (size_t i = 0; i < k.tag.size(); ++i) k.tag[i] = static_cast<uint8_t>(9 * i + 4);
  m.push_back(k);
  return m;
}

}  // namespace sparring::test
