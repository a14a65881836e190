// Contact-based exploration (the LLC paper's data) and its file format.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "controllers/learning/locomotion_env.h"
#include "controllers/llc/exploration.h"
#include "engine/asset_error.h"
#include "engine/scene_def.h"
#include "test_files.h"

using namespace sparring;

namespace {

MakeLocomotionEnv locomotion(const std::string& name, int repeat = 12) {
  return [name, repeat] {
    EnvOptions o;
    o.actionRepeat = repeat;
    std::unique_ptr<Env> e = makeEnv(name, assetDir(), o);
    return std::unique_ptr<LocomotionEnv>(dynamic_cast<LocomotionEnv*>(e.release()));
  };
}

ExplorationData small(const std::string& method, int threads, uint64_t seed = 3, const std::string& env = "hopper") {
  ExplorationOptions o;
  o.method = method;
  o.tuples = 200;
  o.threads = threads;
  o.seed = seed;
  o.actionRepeat = 12;
  return explore(env, locomotion(env), o);
}

}  // namespace

TEST_CASE("exploration data is the same at 1 and 2 threads and chains each episode's steps", "[llc]") {
  for (const char* method : {"contact", "naive"}) {
    INFO(method);
    const ExplorationData one = small(method, 1), two = small(method, 2);
    CHECK(one.observations == two.observations);
    CHECK(one.actions == two.actions);
    CHECK(one.next == two.next);
    CHECK(small(method, 1, 4).observations != one.observations);
    const int per = one.stepsPerEpisode;
    CHECK(per == (std::string(method) == "contact" ? 5 : 100));
    for (long k = 0; k < one.size(); ++k) {
      CHECK(one.parent[k] == (k % per == 0 ? -1 : k - 1));
      // A continuation starts where its parent ended: the LLC's target sequences.
      if (one.parent[k] >= 0) CHECK(one.observations.col(k) == one.next.col(one.parent[k]));
    }
    CHECK(one.actions.cwiseAbs().maxCoeff() <= 1.0);
    CHECK(one.stepSeconds == Approx(0.096));
  }
}

TEST_CASE("contact starts touch down from above: none in the ground, most within a centimetre of it", "[llc]") {
  auto env = locomotion("walker2d")();
  ExplorationOptions o;
  o.tuples = 5;
  const ExplorationData ranges = explore("walker2d", locomotion("walker2d"), o);
  CHECK((ranges.jointHigh - ranges.jointLow).minCoeff() > 0.3);  // the air phase moved every joint
  std::mt19937_64 rng(5);
  int grounded = 0, touching = 0, n = 60;
  double lowest = 1e9, highest = -1e9;
  for (int i = 0; i < n; ++i) {
    CharacterPose p = contactStart(*env, ranges.jointLow, ranges.jointHigh, rng);
    grounded += env->touchesGround();
    lowest = std::min(lowest, p.rootPosition.z()), highest = std::max(highest, p.rootPosition.z());
    p.rootPosition.z() -= 0.011;
    Eigen::VectorXd obs(env->spec().observations);
    env->resetToPose(p, obs);
    touching += env->touchesGround();
  }
  CHECK(grounded == 0);
  // Half the starts get no extra height (p 0.5): those touch down within 1 cm.
  CHECK(touching >= n * 0.35);
  CHECK(touching <= n * 0.75);
  CHECK(highest - lowest > 0.3);  // poses and heights vary
}

TEST_CASE("an exploration file round-trips and bad files are named with their problem", "[llc]") {
  const ExplorationData d = small("contact", 1);
  const test::TempDir dir;
  const std::string path = dir.file("hopper-contact.bin");
  saveExploration(d, path);
  const ExplorationData back = loadExploration(path);
  CHECK(back.env == "hopper");
  CHECK(back.method == "contact");
  CHECK(back.actionRepeat == 12);
  CHECK(back.observationNames == d.observationNames);
  CHECK(back.observations == d.observations);
  CHECK(back.actions == d.actions);
  CHECK(back.next == d.next);
  CHECK(back.parent == d.parent);
  CHECK(back.jointLow == d.jointLow);
  // Truncated: the file names how many tuples it still holds.
  const auto size = std::filesystem::file_size(path);
  std::filesystem::resize_file(path, size - 100);
  CHECK_THROWS_WITH(loadExploration(path), Catch::Contains("truncated: it holds 199 of its 200 tuples"));
  std::ofstream(dir.file("cycle.json")) << "{\"format\": \"sparring-cycle\"}\n";
  CHECK_THROWS_WITH(loadExploration(dir.file("cycle.json")), Catch::Contains("not an exploration file"));
  std::ofstream(dir.file("v2.bin")) << "sparring-exploration 2\n{}\n";
  CHECK_THROWS_WITH(loadExploration(dir.file("v2.bin")), Catch::Contains("this build reads 'sparring-exploration 1'"));
  CHECK_THROWS_AS(loadExploration(dir.file("missing.bin")), AssetError);
}
