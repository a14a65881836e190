#pragma once
// Running mean and variance of a vector stream (Chan et al.'s batch update, as in
// Gymnasium's NormalizeObservation), and the normalization it gives.
#include <Eigen/Core>

namespace sparring {

class RunningNormalizer {
 public:
  RunningNormalizer() = default;
  explicit RunningNormalizer(int size, double clip = 10)
      : mean_(Eigen::VectorXd::Zero(size)), var_(Eigen::VectorXd::Ones(size)), clip_(clip) {}

  // Columns are samples.
  void update(const Eigen::MatrixXd& batch) {
    const double n = static_cast<double>(batch.cols());
    if (n == 0) return;
    const Eigen::VectorXd batchMean = batch.rowwise().mean();
    const Eigen::VectorXd batchVar = (batch.colwise() - batchMean).array().square().rowwise().mean();
    const Eigen::VectorXd delta = batchMean - mean_;
    const double total = count_ + n;
    mean_ += delta * (n / total);
    var_ = (var_ * count_ + batchVar * n + delta.cwiseAbs2() * (count_ * n / total)) / total;
    count_ = total;
  }
  template <class In, class Out>
  void normalize(const In& x, Out& y) const {
    y = ((x.colwise() - mean_).array().colwise() / (var_.array() + 1e-8).sqrt()).cwiseMax(-clip_).cwiseMin(clip_).matrix();
  }
  int size() const { return static_cast<int>(mean_.size()); }
  Eigen::VectorXd& mean() { return mean_; }
  Eigen::VectorXd& variance() { return var_; }
  double& count() { return count_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::VectorXd& variance() const { return var_; }
  double count() const { return count_; }

 private:
  Eigen::VectorXd mean_, var_;
  double count_ = 1e-4;  // Gymnasium's epsilon: the first batch dominates
  double clip_ = 10;
};

}  // namespace sparring
