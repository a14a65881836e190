// Bit-identical simulation: repeat runs, capture/restore, clones, and worlds
// stepped concurrently on threads (the solver RNG is per world, see ode_runtime.h).
#include <catch2/catch.hpp>
#include <cstdio>
#include <thread>
#include <vector>

#include "engine/reference_motion.h"
#include "engine/world.h"
#include "test_scenes.h"

using namespace sparring;

namespace {
uint64_t runReference(World& w, int steps) {
  for (int i = 0; i < steps; ++i) stepReferenceMotion(w);
  return w.stateHash();
}

// Recorded from this build of the reference scene (ring + reference motion, 1000
// steps). If physics changes on purpose, update it; if it changes by accident, the
// test has done its job.
constexpr uint64_t kRingHashAt1000 = 0x6798c08e2c5fdf66ull;  // since contacts are collided in a fixed order
}  // namespace

TEST_CASE("the reference motion really exercises contacts and the solver RNG", "[determinism]") {
  World w(test::ringScene());
  const uint32_t seed0 = w.capture().solverSeed;
  int contactSteps = 0, betweenBoxers = 0;
  for (int i = 0; i < 1000; ++i) {
    stepReferenceMotion(w);
    contactSteps += !w.contacts().empty();
    for (const auto& c : w.contacts()) betweenBoxers += (c.a.character != c.b.character && !c.b.isGround());
  }
  CHECK(contactSteps > 50);
  CHECK(betweenBoxers > 10);
  CHECK(w.capture().solverSeed != seed0);  // QuickStep drew from the per-world RNG
}

TEST_CASE("the same scene and actions give a bit-identical state after 1000 steps", "[determinism]") {
  World a(test::ringScene()), b(test::ringScene());
  const uint64_t ha = runReference(a, 1000), hb = runReference(b, 1000);
  CHECK(ha == hb);
  std::printf("reference ring hash after 1000 steps: 0x%016llx\n", static_cast<unsigned long long>(ha));
  CHECK(ha == kRingHashAt1000);
}

TEST_CASE("restore(capture()) mid-way changes nothing", "[determinism]") {
  World plain(test::ringScene()), restored(test::ringScene());
  runReference(plain, 400);
  runReference(restored, 400);
  restored.restore(restored.capture());
  CHECK(runReference(plain, 600) == runReference(restored, 600));
}

TEST_CASE("a state captured mid-way continues identically in another world", "[determinism]") {
  World source(test::ringScene());
  runReference(source, 500);
  const WorldState mid = source.capture();
  const uint64_t expected = runReference(source, 500);

  World other(test::ringScene());
  runReference(other, 123);  // some unrelated history
  other.restore(mid);
  CHECK(runReference(other, 500) == expected);

  // And the source itself, rewound.
  source.restore(mid);
  CHECK(runReference(source, 500) == expected);
}

TEST_CASE("clones continue bit-identically", "[determinism]") {
  World source(test::ringScene());
  runReference(source, 300);
  auto clone = source.clone();
  CHECK(clone->stateHash() == source.stateHash());
  CHECK(runReference(*clone, 300) == runReference(source, 300));
}

TEST_CASE("worlds stepped concurrently on threads match worlds stepped one after another", "[determinism]") {
  constexpr int kWorlds = 4;
  // Different histories per world, so the worlds' solver seeds and contact sets differ.
  auto prepare = [](int k) {
    auto w = std::make_unique<World>(test::ringScene());
    runReference(*w, 50 * k);
    return w;
  };
  std::vector<uint64_t> sequential(kWorlds), concurrent(kWorlds);
  for (int k = 0; k < kWorlds; ++k) {
    auto w = prepare(k);
    sequential[k] = runReference(*w, 1000);
  }
  std::vector<std::unique_ptr<World>> worlds;
  for (int k = 0; k < kWorlds; ++k) worlds.push_back(prepare(k));
  std::vector<std::thread> threads;
  for (int k = 0; k < kWorlds; ++k)
    threads.emplace_back([&, k] { concurrent[k] = runReference(*worlds[k], 1000); });
  for (auto& t : threads) t.join();
  for (int k = 0; k < kWorlds; ++k) CHECK(concurrent[k] == sequential[k]);
}

TEST_CASE("restoring a state from another scene is refused", "[determinism]") {
  World ring(test::ringScene());
  World single(singleCharacterScene(test::sphereCharacter()));
  CHECK_THROWS_AS(single.restore(ring.capture()), std::invalid_argument);
}
