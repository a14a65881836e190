#pragma once
// A multilayer perceptron on Eigen, with its parameters in one flat vector (so that
// Adam, gradient clipping, save/load and finite-difference checks treat a network as
// a vector). Samples are columns. forward() keeps what backward() needs; infer() is
// the allocation-free single-state path that policies run inside rollouts.
//
// The parameters are double. The batch passes run in double (Eigen) by default, or in
// single precision through the dense kernels (dense_kernels.h), several times faster:
// what training uses; finite-difference checks need double.
#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

namespace sparring {

enum class Activation { Linear, Tanh, Relu, LeakyRelu, Swish };
enum class Precision { Double, Single };

// LeakyRelu's negative slope is 0.2, TensorFlow's default, which PPO-CMA's code uses.
constexpr double kLeakySlope = 0.2;

const char* activationName(Activation a);
bool parseActivation(const std::string& name, Activation& out);  // false: unknown name

class Mlp {
 public:
  Mlp() = default;
  // widths: inputs, hidden..., outputs. Hidden layers use `hidden`, the last `output`.
  Mlp(std::vector<int> widths, Activation hidden, Activation output = Activation::Linear);

  // Orthogonal weights (Saxe et al.), hidden layers scaled by hiddenGain and the last
  // by outputGain; zero biases. The standard PPO initialization.
  void initOrthogonal(std::mt19937_64& rng, double hiddenGain, double outputGain);

  int inputs() const { return widths_.empty() ? 0 : widths_.front(); }
  int outputs() const { return widths_.empty() ? 0 : widths_.back(); }
  int layers() const { return static_cast<int>(widths_.size()) - 1; }
  const std::vector<int>& widths() const { return widths_; }
  Activation hiddenActivation() const { return hidden_; }
  Activation outputActivation() const { return output_; }
  long parameterCount() const { return static_cast<long>(params_.size()); }
  Eigen::VectorXd& parameters() { return params_; }
  // The arithmetic of forward() and backward() (infer() is always double).
  void setPrecision(Precision p) { precision_ = p; }
  Precision precision() const { return precision_; }
  const Eigen::VectorXd& parameters() const { return params_; }

  // Batch forward (inputs x B -> outputs x B); keeps the activations for backward.
  const Eigen::MatrixXd& forward(const Eigen::MatrixXd& x);
  // Given dLoss/dOutput (outputs x B) of the last forward, adds dLoss/dParameters to
  // grad (same layout as parameters()). If dInput is given, it gets dLoss/dInput.
  void backward(const Eigen::MatrixXd& dOutput, Eigen::VectorXd& grad, Eigen::MatrixXd* dInput = nullptr);

  // One state, no allocation after the first call on a thread.
  void infer(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y) const;

 private:
  long weightOffset(int layer) const { return offsets_[layer]; }
  long biasOffset(int layer) const { return offsets_[layer] + long(widths_[layer + 1]) * widths_[layer]; }
  Activation activationOf(int layer) const { return layer + 1 == layers() ? output_ : hidden_; }
  const Eigen::MatrixXd& forwardSingle(const Eigen::MatrixXd& x);
  void backwardSingle(const Eigen::MatrixXd& dOutput, Eigen::VectorXd& grad, Eigen::MatrixXd* dInput);

  std::vector<int> widths_;
  Activation hidden_ = Activation::Tanh, output_ = Activation::Linear;
  std::vector<long> offsets_;
  Eigen::VectorXd params_;
  // forward cache: pre-activations z[l] and outputs a[l] (a[0] = input)
  std::vector<Eigen::MatrixXd> z_, a_;
  Eigen::MatrixXd delta_, below_;  // backward scratch
  Precision precision_ = Precision::Double;
  // The single-precision passes' state: the weights as float, and per layer the
  // pre-activations and outputs, feature-major (the kernels' layout).
  struct SingleCache {
    std::vector<float> weights, delta, below, gradient;
    std::vector<std::vector<float>> z, a;
    int batch = 0;
  } single_;
  Eigen::MatrixXd singleOutput_;
};

}  // namespace sparring
