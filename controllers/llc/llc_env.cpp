#include "controllers/llc/llc_env.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sparring {

LlcEnv::LlcEnv(std::unique_ptr<LocomotionEnv> inner, Llc llc, const std::string& file) : inner_(std::move(inner)), llc_(std::move(llc)) {
  const EnvSpec& in = inner_->spec();
  if (llc_.env != in.name) throw std::invalid_argument(file + " is an LLC of '" + llc_.env + "', not of '" + in.name + "'");
  if (llc_.observationNames != inner_->observationNames())
    throw std::invalid_argument(file + " was trained on another observation layout of '" + in.name + "' (" +
                                std::to_string(llc_.observations()) + " entries; the env has " + std::to_string(in.observations) + ")");
  if (llc_.policy.actions() != in.actions) throw std::invalid_argument(file + " acts on " + std::to_string(llc_.policy.actions()) + " DOFs, the env has " + std::to_string(in.actions));
  spec_ = in;
  spec_.name = in.name + "+llc";
  spec_.actions = llc_.observations() * llc_.horizon;
  spec_.low = Eigen::VectorXd::Constant(spec_.actions, -1);
  spec_.high = Eigen::VectorXd::Constant(spec_.actions, 1);
  obs_.resize(in.observations);
  innerAction_.resize(in.actions);
  targets_.resize(llc_.observations(), llc_.horizon);
}

void LlcEnv::reset(uint64_t seed, Eigen::Ref<Eigen::VectorXd> observation) {
  inner_->reset(seed, obs_);
  observation = obs_;
}

void LlcEnv::restore(const EnvSnapshot& snapshot) {
  inner_->restore(snapshot);
  inner_->observe(obs_);  // the LLC acts on the restored state's observation
}

StepResult LlcEnv::step(const Eigen::Ref<const Eigen::VectorXd>& action, Eigen::Ref<Eigen::VectorXd> observation) {
  const int n = llc_.observations();
  for (int h = 0; h < llc_.horizon; ++h)
    for (int i = 0; i < n; ++i) {
      const double a = std::isfinite(action[h * n + i]) ? std::clamp(action[h * n + i], -1.0, 1.0) : 0.0;
      targets_(i, h) = llc_.stateMean[i] + a * llc_.stateSd[i];
    }
  llc_.act(obs_, targets_, innerAction_);
  const StepResult r = inner_->step(innerAction_, obs_);
  observation = obs_;
  return r;
}

}  // namespace sparring
