// Forward kinematics: a pose set by setPose is the pose the world then observes, with
// every joint's anchor shared by its two bones.
#include <catch2/catch.hpp>
#include <Eigen/Geometry>
#include <random>

#include "engine/pose.h"
#include "engine/scene_def.h"
#include "engine/world.h"

using namespace sparring;

namespace {

CharacterPose randomPose(const World& w, std::mt19937_64& rng, bool planar) {
  std::uniform_real_distribution<double> u(0, 1), s(-1, 1);
  const CharacterDef& def = w.character(0);
  CharacterPose p = currentPose(w, 0);
  int d = 0;
  for (const JointDef& j : def.joints)
    for (const DofDef& dof : j.dofs) {
      p.angles[d] = dof.lo + (dof.hi - dof.lo) * (0.05 + 0.9 * u(rng));
      p.rates[d++] = 3 * s(rng);
    }
  p.rootPosition += Eigen::Vector3d(s(rng), planar ? 0 : s(rng), 0.5 + u(rng));
  if (planar) {
    p.rootRotation = Eigen::AngleAxisd(s(rng), Eigen::Vector3d::UnitY()) * p.rootRotation;
    p.rootVelocity = Eigen::Vector3d(s(rng), 0, s(rng));
    p.rootAngularVelocity = Eigen::Vector3d(0, s(rng), 0);
  } else {
    p.rootRotation = Eigen::Quaterniond::UnitRandom().toRotationMatrix() * p.rootRotation;
    p.rootVelocity = Eigen::Vector3d(s(rng), s(rng), s(rng));
    p.rootAngularVelocity = Eigen::Vector3d(s(rng), s(rng), s(rng));
  }
  return p;
}

}  // namespace

TEST_CASE("setPose puts hinge and ball characters in the pose the world then observes", "[world][pose]") {
  for (const char* name : {"walker2d", "humanoid", "halfcheetah", "hopper"}) {
    World w(loadScene(assetPath(std::string("scenes/") + name + ".json")));
    const CharacterDef& def = w.character(0);
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 5; ++trial) {
      const CharacterPose want = randomPose(w, rng, def.rootPlanar);
      setPose(w, 0, want);
      const CharacterPose got = currentPose(w, 0);
      INFO(name << " trial " << trial);
      CHECK((got.rootPosition - want.rootPosition).norm() < 1e-12);
      CHECK((got.rootRotation - want.rootRotation).norm() < 1e-9);
      CHECK((got.rootVelocity - want.rootVelocity).norm() < 1e-12);
      for (size_t d = 0; d < want.angles.size(); ++d) {
        INFO("dof " << def.dofNames()[d]);
        CHECK(got.angles[d] == Approx(want.angles[d]).margin(1e-9));
        CHECK(got.rates[d] == Approx(want.rates[d]).margin(1e-9));
      }
      // Each joint's anchor, carried by the parent and by the child, is one point.
      for (const JointDef& j : def.joints) {
        auto carried = [&](int bone) {
          const Eigen::Matrix3d rest = def.bones[bone].rotation.toRotationMatrix();
          return Eigen::Vector3d(w.bonePosition(0, bone) + w.boneRotation(0, bone) * rest.transpose() * (j.anchor - def.bones[bone].position));
        };
        CHECK((carried(j.parent) - carried(j.child)).norm() < 1e-9);
        // ... and it moves as one point: the same velocity seen from both bones.
        auto velocity = [&](int bone) {
          return Eigen::Vector3d(w.boneLinearVelocity(0, bone) + w.boneAngularVelocity(0, bone).cross(carried(bone) - w.bonePosition(0, bone)));
        };
        CHECK((velocity(j.parent) - velocity(j.child)).norm() < 1e-9);
      }
    }
  }
}

TEST_CASE("setPose refuses a pose of the wrong size", "[world][pose]") {
  World w(loadScene(assetPath("scenes/hopper.json")));
  CharacterPose p = currentPose(w, 0);
  p.angles.pop_back();
  CHECK_THROWS_WITH(setPose(w, 0, p), Catch::Contains("joint angles and rates expected"));
}
