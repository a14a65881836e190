#pragma once
// Where a boxer's arm must go to put a hand on a point, now: damped least-squares inverse
// kinematics of the joints from the hand up to the shoulder, on a scratch world (the
// rest of the body as it stands). The controller seeds a new command's first search with
// it, so that the plan it commits to already heads for the target.
#include <Eigen/Core>
#include <vector>

#include "engine/world.h"

namespace sparring {

class ArmReach {
 public:
  // The DOFs of the (up to) `joints` joints from effector `effector`'s bone toward the root.
  ArmReach(const CharacterDef& character, int effector, int joints = 3);

  // Joint angles for every DOF of character c: the pose of `now` with the arm's DOFs moved
  // so that the effector comes as near `target` as the joint limits allow. Leaves
  // `scratch` in a posed state (restore it before simulating).
  std::vector<double> solve(World& scratch, const WorldState& now, int c, const Eigen::Vector3d& target) const;

  const std::vector<int>& dofs() const { return dofs_; }

 private:
  int effector_;
  std::vector<int> dofs_;
  std::vector<double> lo_, hi_;
};

}  // namespace sparring
