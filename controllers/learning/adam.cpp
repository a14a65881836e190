#include "controllers/learning/adam.h"

#include <cmath>
#include <stdexcept>

namespace sparring {

Adam::Adam(long parameters, AdamOptions options)
    : options_(options), m_(Eigen::VectorXd::Zero(parameters)), v_(Eigen::VectorXd::Zero(parameters)) {}

void Adam::step(Eigen::VectorXd& params, const Eigen::VectorXd& grad) {
  if (grad.size() != m_.size() || params.size() != m_.size()) throw std::logic_error("Adam: parameter count changed");
  ++t_;
  m_ = options_.beta1 * m_ + (1 - options_.beta1) * grad;
  v_ = options_.beta2 * v_ + (1 - options_.beta2) * grad.cwiseAbs2();
  const double c1 = 1 - std::pow(options_.beta1, double(t_)), c2 = 1 - std::pow(options_.beta2, double(t_));
  params.array() -= options_.learningRate * (m_.array() / c1) / ((v_.array() / c2).sqrt() + options_.epsilon);
}

double clipGradientNorm(std::initializer_list<Eigen::VectorXd*> grads, double maxNorm) {
  double sq = 0;
  for (auto* g : grads) sq += g->squaredNorm();
  const double norm = std::sqrt(sq);
  if (maxNorm > 0 && norm > maxNorm) {
    const double scale = maxNorm / (norm + 1e-6);
    for (auto* g : grads) *g *= scale;
  }
  return norm;
}

}  // namespace sparring
