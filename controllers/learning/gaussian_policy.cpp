#include "controllers/learning/gaussian_policy.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sparring {

namespace {
double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }
double logit(double p) { return std::log(p / (1 - p)); }
}  // namespace

Eigen::RowVectorXd GaussianLogProb::value(const Eigen::MatrixXd& a, const Eigen::MatrixXd& mean, const Eigen::MatrixXd& logStd) {
  const Eigen::ArrayXXd z = (a - mean).array() * (-logStd.array()).exp();
  const double c = 0.5 * std::log(2 * std::numbers::pi);
  return (-0.5 * z.square() - logStd.array() - c).colwise().sum().matrix();
}

void GaussianLogProb::gradients(const Eigen::MatrixXd& a, const Eigen::MatrixXd& mean, const Eigen::MatrixXd& logStd,
                                Eigen::MatrixXd& dMean, Eigen::MatrixXd& dLogStd) {
  const Eigen::ArrayXXd invStd = (-logStd.array()).exp();
  const Eigen::ArrayXXd z = (a - mean).array() * invStd;
  dMean = (z * invStd).matrix();
  dLogStd = (z.square() - 1).matrix();
}

double GaussianLogProb::entropy(const Eigen::VectorXd& logStd) {
  return (logStd.array() + 0.5 + 0.5 * std::log(2 * std::numbers::pi)).sum();
}

GaussianPolicy::GaussianPolicy(int observations, Eigen::VectorXd low, Eigen::VectorXd high, const PolicyOptions& config,
                               std::mt19937_64& rng)
    : config_(config), low_(std::move(low)), high_(std::move(high)) {
  if (low_.size() != high_.size() || low_.size() < 1 || ((high_ - low_).array() <= 0).any())
    throw std::invalid_argument("policy: action bounds must be non-empty with low < high");
  maxLogVar_ = (high_ - low_).array().square().log();
  std::vector<int> widths{observations};
  widths.insert(widths.end(), config.hidden.begin(), config.hidden.end());
  widths.push_back(static_cast<int>(low_.size()));
  const double hiddenGain = config.activation == Activation::Tanh ? 1.0 : std::sqrt(2.0);
  mean_ = Mlp(widths, config.activation);
  mean_.initOrthogonal(rng, hiddenGain, 0.01);  // a near-constant initial mean
  const Eigen::VectorXd halfRange = 0.5 * (high_ - low_);
  const Eigen::VectorXd initLogStd = (config.initStd * halfRange).array().log();
  if (config.std == StdMode::Free) {
    freeLogStd_ = initLogStd;
  } else {
    std_ = Mlp(widths, config.activation);
    std_.initOrthogonal(rng, hiddenGain, 0.01);
    // Output biases give the initial std (through the squashing if any).
    Eigen::VectorXd bias = initLogStd;
    if (config.softClip) {
      const Eigen::VectorXd hi = maxLogVar();
      for (int i = 0; i < bias.size(); ++i) {
        const double p = std::clamp((2 * initLogStd[i] - minLogVar()) / (hi[i] - minLogVar()), 1e-6, 1 - 1e-6);
        bias[i] = logit(p);
      }
    }
    std_.parameters().tail(bias.size()) = bias;
  }
}

double GaussianPolicy::minLogVar() const { return std::log(0.01 * 0.01); }

void GaussianPolicy::forward(const Eigen::MatrixXd& obs, Eigen::MatrixXd& mean, Eigen::MatrixXd& logStd) {
  batch_ = static_cast<int>(obs.cols());
  meanRaw_ = mean_.forward(obs);
  if (config_.softClip) {
    mean = meanRaw_.unaryExpr([](double x) { return sigmoid(x); });
    mean = (mean.array().colwise() * (high_ - low_).array()).colwise() + low_.array();
  } else {
    mean = meanRaw_;
  }
  if (config_.std == StdMode::Free) {
    logStd = freeLogStd_.replicate(1, batch_);
    return;
  }
  stdRaw_ = std_.forward(obs);
  if (config_.softClip) {
    const Eigen::VectorXd span = maxLogVar().array() - minLogVar();
    logStd = stdRaw_.unaryExpr([](double x) { return sigmoid(x); });
    logStd = 0.5 * ((logStd.array().colwise() * span.array()) + minLogVar()).matrix();
  } else {
    logStd = stdRaw_;
  }
}

void GaussianPolicy::backwardMean(const Eigen::MatrixXd& dMean, Eigen::VectorXd& grad) {
  if (!config_.softClip) return mean_.backward(dMean, grad);
  const Eigen::ArrayXXd s = meanRaw_.unaryExpr([](double x) { return sigmoid(x); }).array();
  Eigen::ArrayXXd slope = s * (1 - s);
  slope.colwise() *= (high_ - low_).array();
  const Eigen::MatrixXd dRaw = (dMean.array() * slope).matrix();
  mean_.backward(dRaw, grad);
}

void GaussianPolicy::backwardStd(const Eigen::MatrixXd& dLogStd, Eigen::VectorXd& grad) {
  if (config_.std == StdMode::Free) {
    if (grad.size() != freeLogStd_.size()) grad = Eigen::VectorXd::Zero(freeLogStd_.size());
    grad += dLogStd.rowwise().sum();
    return;
  }
  if (!config_.softClip) return std_.backward(dLogStd, grad);
  const Eigen::VectorXd span = maxLogVar().array() - minLogVar();
  const Eigen::ArrayXXd s = stdRaw_.unaryExpr([](double x) { return sigmoid(x); }).array();
  Eigen::ArrayXXd slope = 0.5 * s * (1 - s);
  slope.colwise() *= span.array();
  const Eigen::MatrixXd dRaw = (dLogStd.array() * slope).matrix();
  std_.backward(dRaw, grad);
}

void GaussianPolicy::infer(const Eigen::Ref<const Eigen::VectorXd>& obs, Eigen::Ref<Eigen::VectorXd> mean,
                           Eigen::Ref<Eigen::VectorXd> logStd) const {
  mean_.infer(obs, mean);
  if (config_.softClip)
    for (int i = 0; i < mean.size(); ++i) mean[i] = low_[i] + (high_[i] - low_[i]) * sigmoid(mean[i]);
  if (config_.std == StdMode::Free) {
    logStd = freeLogStd_;
    return;
  }
  std_.infer(obs, logStd);
  if (config_.softClip) {
    for (int i = 0; i < logStd.size(); ++i) logStd[i] = 0.5 * (minLogVar() + (maxLogVar_[i] - minLogVar()) * sigmoid(logStd[i]));
  }
}

void GaussianPolicy::assign(Mlp mean, Mlp std, Eigen::VectorXd freeLogStd) {
  mean_ = std::move(mean);
  std_ = std::move(std);
  freeLogStd_ = std::move(freeLogStd);
}

}  // namespace sparring
