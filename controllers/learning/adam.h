#pragma once
// Adam (Kingma & Ba) over a flat parameter vector, and gradient-norm clipping.
#include <Eigen/Core>
#include <initializer_list>

namespace sparring {

struct AdamOptions {
  double learningRate = 3e-4;
  double beta1 = 0.9, beta2 = 0.999;
  double epsilon = 1e-5;  // PyTorch's default is 1e-8; CleanRL's PPO uses 1e-5
};

class Adam {
 public:
  Adam() = default;
  Adam(long parameters, AdamOptions options);
  // params -= step(grad). The learning rate can change between steps (annealing).
  void step(Eigen::VectorXd& params, const Eigen::VectorXd& grad);
  void setLearningRate(double lr) { options_.learningRate = lr; }
  double learningRate() const { return options_.learningRate; }
  const AdamOptions& options() const { return options_; }
  // The moments and step count, for checkpoints.
  Eigen::VectorXd& firstMoment() { return m_; }
  Eigen::VectorXd& secondMoment() { return v_; }
  long& steps() { return t_; }

 private:
  AdamOptions options_;
  Eigen::VectorXd m_, v_;
  long t_ = 0;
};

// Scales the gradients together so that their joint L2 norm is at most maxNorm
// (<= 0: no clipping). Returns the norm before clipping.
double clipGradientNorm(std::initializer_list<Eigen::VectorXd*> grads, double maxNorm);

}  // namespace sparring
