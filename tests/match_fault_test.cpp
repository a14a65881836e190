// A match core meets a state it cannot carry: it keeps the last good one and says why,
// and players' targets, however hostile, do not lead it there.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "game/content.h"
#include "game/match_core.h"

using namespace sparring;

TEST_CASE("a state past the wire's range is not taken: the core keeps the last good one and says why", "[match]") {
  const Content content = loadContent();
  MatchCore core(content.scene, content.rules, Quantization::On);
  core.tick({}, {});
  const uint64_t good = core.checksum();
  WorldState far = core.state();
  far.bodies[0].position[0] = 1e39;  // a double, beyond any float
  core.restore(far, core.tickCount());
  CHECK_THAT(core.fault(), Catch::Contains("does not encode"));
  CHECK(core.checksum() == good);
  CHECK(core.state().bodies[0].position[0] < 10);
  core.tick({}, {});
  CHECK(core.checksum() == good);  // a faulted core does nothing
  core.rematch();
  CHECK(core.fault().empty());
  core.tick({}, {});
  CHECK(core.fault().empty());
}

TEST_CASE("a non-finite state ends an unquantized match's ticks as well", "[match]") {
  const Content content = loadContent();
  MatchCore core(content.scene, content.rules, Quantization::Off);
  WorldState bad = core.state();
  bad.bodies[1].linearVelocity[2] = std::nan("");
  core.restore(bad, 0);
  CHECK_THAT(core.fault(), Catch::Contains("not finite"));
}

TEST_CASE("hostile targets within the joint limits never drive the physics to a state that does not encode", "[match]") {
  // Each tick both boxers jump between random extremes of their joint limits (any
  // target beyond is clamped to them): the worst a player's inputs can ask for.
  const Content content = loadContent();
  MatchCore core(content.scene, content.rules, Quantization::On);
  std::mt19937_64 rng(41);
  const int dofs = core.shape().dofs[0];
  std::vector<double> a(dofs), b(dofs);
  std::bernoulli_distribution flip(0.5);
  double fastest = 0;
  for (int t = 0; t < 1200 && core.fault().empty(); ++t) {
    for (auto* v : {&a, &b})
      for (double& x : *v) x = flip(rng) ? 1e6 : -1e6;
    core.tick(a, b);
    for (const BodyState& body : core.state().bodies)
      fastest = std::max(fastest, std::hypot(body.linearVelocity[0], body.linearVelocity[1], body.linearVelocity[2]));
  }
  INFO("fastest body " << fastest << " m/s");
  CHECK(core.fault().empty());
  CHECK(fastest < 32);  // inside the wire's velocity range, so nothing was clamped either
}
