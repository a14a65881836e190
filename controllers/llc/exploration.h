#pragma once
// Contact-based exploration and its naive baseline (the LLC paper, Publication V,
// section B1): (state, action, next state) tuples of an
// ODE locomotion env at the LLC's control rate, the data an LLC is pre-trained on and
// whose continuations become its RL targets.
//
// contact: the joint ranges are found in the air first (the rest pose lifted 1 m, 500
//   random actions, the root put back up whenever a bone touches the ground). Each
//   episode then draws a rotation and a velocity scale s_r, s_v ~ U(0, 1): the root
//   turned from its rest orientation toward a random one by s_r (planar: about y by
//   U(-pi, pi) s_r); root velocity N(0, 4 s_v), root angular velocity N(0, pi/2 s_v),
//   joint rates N(0, pi s_v), each clipped at 2 sd (planar: in the plane); joint angles
//   rest + s_r (U[min, max] - rest). The character is lowered in 1 cm steps to its first
//   contact, backed off to the last height without one, and raised by U(0, 1) m (p 0.1)
//   or U(0, 0.05) m (p 0.4); 5 steps of uniform random actions follow.
// naive: 100 steps of uniform random actions from the env's own reset. An episode runs
//   its steps whatever happens (a fall does not end it), so every episode holds the same
//   number of tuples and the data is the same at any thread count.
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "controllers/learning/communicator.h"
#include "engine/pose.h"

namespace sparring {

class LocomotionEnv;

struct ExplorationOptions {
  std::string method = "contact";  // contact or naive
  long tuples = 100000;
  uint64_t seed = 1;
  int threads = 1;
  int stepsPerEpisode = 0;  // 0: 5 (contact) or 100 (naive)
  int actionRepeat = 1;     // the repeat the env is made with: recorded in the data
};

struct ExplorationData {
  std::string env, method;
  int actionRepeat = 1;      // env steps per action
  double stepSeconds = 0;    // simulated seconds per tuple
  uint64_t seed = 0;
  int stepsPerEpisode = 0;
  std::vector<std::string> observationNames;
  Eigen::VectorXd jointLow, jointHigh;          // contact: the joint ranges found in the air
  Eigen::MatrixXd observations, actions, next;  // a column per tuple
  std::vector<int64_t> parent;                  // the tuple this one continues, -1 for an episode's first
  long size() const { return static_cast<long>(parent.size()); }
};

// env: makes the env to explore (its options carry the action repeat). progress: called
// from the calling thread with (tuples done, total) about twice a second. Throws
// std::invalid_argument for an unknown method or a tuple count below one episode.
// Over several ranks (an MPI job) rank r runs episodes r, r + K, ... and every rank gets
// the whole data, the same as one process collects.
using MakeLocomotionEnv = std::function<std::unique_ptr<LocomotionEnv>()>;
ExplorationData explore(const std::string& envName, const MakeLocomotionEnv& env, const ExplorationOptions& options,
                        const std::function<void(long, long)>& progress = {}, Communicator& comm = singleProcess());

// One contact start (the method above) from the joint ranges: the env is reset into it;
// its pose is returned.
CharacterPose contactStart(LocomotionEnv& env, const Eigen::VectorXd& jointLow, const Eigen::VectorXd& jointHigh,
                           std::mt19937_64& rng);

// A versioned file: a first line "sparring-exploration 1", a JSON header line (env,
// method, sizes, observation names, joint ranges), then per tuple the observation, the
// action and the next observation as little-endian float64 and the parent as int64.
void saveExploration(const ExplorationData& data, const std::string& path);
// Throws AssetError naming the file and the problem (not an exploration file, another
// version, a header that does not match its sizes, truncated or trailing bytes).
ExplorationData loadExploration(const std::string& path);

}  // namespace sparring
