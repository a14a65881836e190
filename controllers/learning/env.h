#pragma once
// The reinforcement-learning environment interface (Gymnasium's, in C++): reset with
// a seed, step with an action, observe, reward, terminated (a real end: a fall) or
// truncated (the time limit). Actions outside the bounds are clipped by the env.
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace sparring {

struct EnvSpec {
  std::string name;
  int observations = 0, actions = 0;
  Eigen::VectorXd low, high;  // action bounds
  int maxSteps = 1000;        // the time limit: truncated after this many steps
};

struct StepResult {
  double reward = 0;
  bool terminated = false, truncated = false;
  bool done() const { return terminated || truncated; }
};

class Env {
 public:
  virtual ~Env() = default;
  virtual const EnvSpec& spec() const = 0;
  virtual void reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) = 0;
  virtual StepResult step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) = 0;
  // The physical state as named columns, for rollout CSVs and viewers.
  virtual std::vector<std::string> stateNames() const = 0;
  virtual std::vector<double> state() const = 0;
};

// A fresh environment by name; assetsDir holds the characters and scenes.
std::unique_ptr<Env> makeEnv(const std::string& name, const std::string& assetsDir);
std::vector<std::string> envNames();

// Seeds for derived streams (env i's episode e, an iteration's sampling...):
// splitmix64 of the combination, so nearby inputs give unrelated seeds.
uint64_t mixSeed(uint64_t a, uint64_t b, uint64_t c = 0);

}  // namespace sparring
