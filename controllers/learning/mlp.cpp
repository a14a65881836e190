#include "controllers/learning/mlp.h"

#include "controllers/learning/dense_kernels.h"

#include <Eigen/QR>
#include <cmath>
#include <stdexcept>

namespace sparring {

namespace {

// y = f(z), coefficient by coefficient in one pass (so y may be z itself).
template <class Z, class Y>
void activateInto(Activation f, const Z& z, Y& y) {
  switch (f) {
    case Activation::Linear: y = z; break;
    case Activation::Tanh: y = z.array().tanh(); break;
    case Activation::Relu: y = z.array().max(0.0); break;
    case Activation::LeakyRelu: y = z.array().max(kLeakySlope * z.array()); break;  // slope < 1
    case Activation::Swish: y = z.array() / (1.0 + (-z.array()).exp()); break;
  }
}

// d = d * f'(z), with y = f(z) given for the activations whose derivative uses it.
void multiplyDerivative(Activation f, const Eigen::MatrixXd& z, const Eigen::MatrixXd& y, Eigen::MatrixXd& d) {
  switch (f) {
    case Activation::Linear: break;
    case Activation::Tanh: d.array() *= 1.0 - y.array().square(); break;
    case Activation::Relu: d = (z.array() > 0).select(d.array(), 0.0); break;
    case Activation::LeakyRelu: d = (z.array() > 0).select(d.array(), kLeakySlope * d.array()); break;
    case Activation::Swish: {
      const Eigen::ArrayXXd s = 1.0 / (1.0 + (-z.array()).exp());
      d.array() *= s + z.array() * s * (1.0 - s);
      break;
    }
  }
}

}  // namespace

const char* activationName(Activation a) {
  switch (a) {
    case Activation::Linear: return "linear";
    case Activation::Tanh: return "tanh";
    case Activation::Relu: return "relu";
    case Activation::LeakyRelu: return "leaky_relu";
    case Activation::Swish: return "swish";
  }
  return "?";
}

bool parseActivation(const std::string& name, Activation& out) {
  for (Activation a : {Activation::Linear, Activation::Tanh, Activation::Relu, Activation::LeakyRelu, Activation::Swish})
    if (name == activationName(a)) return out = a, true;
  return false;
}

Mlp::Mlp(std::vector<int> widths, Activation hidden, Activation output)
    : widths_(std::move(widths)), hidden_(hidden), output_(output) {
  if (widths_.size() < 2) throw std::invalid_argument("an MLP needs at least an input and an output width");
  long total = 0;
  for (size_t l = 0; l + 1 < widths_.size(); ++l) {
    if (widths_[l] < 1 || widths_[l + 1] < 1) throw std::invalid_argument("MLP widths must be positive");
    offsets_.push_back(total);
    total += long(widths_[l + 1]) * (widths_[l] + 1);
  }
  params_ = Eigen::VectorXd::Zero(total);
}

void Mlp::initOrthogonal(std::mt19937_64& rng, double hiddenGain, double outputGain) {
  std::normal_distribution<double> normal(0, 1);
  for (int l = 0; l < layers(); ++l) {
    const int out = widths_[l + 1], in = widths_[l];
    // Q of a Gaussian matrix: orthonormal rows or columns, whichever is fewer.
    const int big = std::max(out, in), small = std::min(out, in);
    Eigen::MatrixXd g(big, small);
    for (int j = 0; j < small; ++j)
      for (int i = 0; i < big; ++i) g(i, j) = normal(rng);
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(g);
    Eigen::MatrixXd q = qr.householderQ() * Eigen::MatrixXd::Identity(big, small);
    // Sign fix so the result is uniformly distributed over orthogonal matrices.
    const Eigen::VectorXd d = qr.matrixQR().diagonal();
    for (int j = 0; j < small; ++j)
      if (d[j] < 0) q.col(j) = -q.col(j);
    Eigen::Map<Eigen::MatrixXd> w(params_.data() + weightOffset(l), out, in);
    w = out >= in ? q : Eigen::MatrixXd(q.transpose());
    w *= l + 1 == layers() ? outputGain : hiddenGain;
    params_.segment(biasOffset(l), out).setZero();
  }
}

const Eigen::MatrixXd& Mlp::forward(const Eigen::MatrixXd& x) {
  if (x.rows() != inputs()) throw std::invalid_argument("MLP input has the wrong size");
  if (precision_ == Precision::Single) return forwardSingle(x);
  z_.resize(layers());
  a_.resize(layers() + 1);
  a_[0] = x;
  for (int l = 0; l < layers(); ++l) {
    const int out = widths_[l + 1], in = widths_[l];
    Eigen::Map<const Eigen::MatrixXd> w(params_.data() + weightOffset(l), out, in);
    Eigen::Map<const Eigen::VectorXd> b(params_.data() + biasOffset(l), out);
    z_[l].noalias() = w * a_[l];
    z_[l].colwise() += b;
    activateInto(activationOf(l), z_[l], a_[l + 1]);
  }
  return a_.back();
}

void Mlp::backward(const Eigen::MatrixXd& dOutput, Eigen::VectorXd& grad, Eigen::MatrixXd* dInput) {
  if (precision_ == Precision::Single) return backwardSingle(dOutput, grad, dInput);
  if (a_.empty() || dOutput.rows() != outputs() || dOutput.cols() != a_[0].cols())
    throw std::logic_error("MLP backward without a matching forward");
  if (grad.size() != params_.size()) grad = Eigen::VectorXd::Zero(params_.size());
  // delta_ and below_ keep their storage between calls: no allocation per update step.
  Eigen::MatrixXd& delta = delta_;
  delta = dOutput;
  for (int l = layers() - 1; l >= 0; --l) {
    multiplyDerivative(activationOf(l), z_[l], a_[l + 1], delta);
    const int out = widths_[l + 1], in = widths_[l];
    Eigen::Map<Eigen::MatrixXd> gw(grad.data() + weightOffset(l), out, in);
    gw.noalias() += delta * a_[l].transpose();
    grad.segment(biasOffset(l), out) += delta.rowwise().sum();
    if (l > 0 || dInput) {
      Eigen::Map<const Eigen::MatrixXd> w(params_.data() + weightOffset(l), out, in);
      below_.noalias() = w.transpose() * delta;
      delta.swap(below_);
    }
  }
  if (dInput) *dInput = delta;
}

const Eigen::MatrixXd& Mlp::forwardSingle(const Eigen::MatrixXd& x) {
  SingleCache& c = single_;
  const int n = static_cast<int>(x.cols());
  c.batch = n;
  c.weights.resize(params_.size());
  for (long k = 0; k < params_.size(); ++k) c.weights[k] = static_cast<float>(params_[k]);
  c.z.resize(layers());
  c.a.resize(layers() + 1);
  c.a[0].resize(size_t(inputs()) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < inputs(); ++i) c.a[0][size_t(i) * n + j] = static_cast<float>(x(i, j));
  for (int l = 0; l < layers(); ++l) {
    const int out = widths_[l + 1], in = widths_[l];
    c.z[l].resize(size_t(out) * n);
    c.a[l + 1].resize(size_t(out) * n);
    dense::affine(c.weights.data() + weightOffset(l), c.weights.data() + biasOffset(l), c.a[l].data(), c.z[l].data(), out, in, n);
    dense::activate(activationOf(l), c.z[l].data(), c.a[l + 1].data(), long(out) * n);
  }
  singleOutput_.resize(outputs(), n);
  const std::vector<float>& y = c.a.back();
  for (int j = 0; j < n; ++j)
    for (int o = 0; o < outputs(); ++o) singleOutput_(o, j) = y[size_t(o) * n + j];
  return singleOutput_;
}

void Mlp::backwardSingle(const Eigen::MatrixXd& dOutput, Eigen::VectorXd& grad, Eigen::MatrixXd* dInput) {
  SingleCache& c = single_;
  const int n = c.batch;
  if (c.a.empty() || dOutput.rows() != outputs() || dOutput.cols() != n)
    throw std::logic_error("MLP backward without a matching forward");
  if (grad.size() != params_.size()) grad = Eigen::VectorXd::Zero(params_.size());
  c.delta.resize(size_t(outputs()) * n);
  for (int j = 0; j < n; ++j)
    for (int o = 0; o < outputs(); ++o) c.delta[size_t(o) * n + j] = static_cast<float>(dOutput(o, j));
  for (int l = layers() - 1; l >= 0; --l) {
    const int out = widths_[l + 1], in = widths_[l];
    dense::multiplyDerivative(activationOf(l), c.z[l].data(), c.a[l + 1].data(), c.delta.data(), long(out) * n);
    c.gradient.assign(size_t(out) * (in + 1), 0.0f);  // weights, then biases, as the parameters
    dense::accumulateGradient(c.delta.data(), c.a[l].data(), c.gradient.data(), c.gradient.data() + size_t(out) * in, out, in, n);
    double* g = grad.data() + weightOffset(l);
    for (size_t k = 0; k < c.gradient.size(); ++k) g[k] += c.gradient[k];
    if (l > 0 || dInput) {
      c.below.resize(size_t(in) * n);
      dense::backpropagate(c.weights.data() + weightOffset(l), c.delta.data(), c.below.data(), out, in, n);
      c.delta.swap(c.below);
    }
  }
  if (dInput) {
    dInput->resize(inputs(), n);
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < inputs(); ++i) (*dInput)(i, j) = c.delta[size_t(i) * n + j];
  }
}

void Mlp::infer(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> y) const {
  thread_local Eigen::VectorXd bufferA, bufferB;
  const Eigen::VectorXd* in = nullptr;
  bufferA = x;  // the input may alias y
  in = &bufferA;
  for (int l = 0; l < layers(); ++l) {
    const int out = widths_[l + 1], width = widths_[l];
    Eigen::Map<const Eigen::MatrixXd> w(params_.data() + weightOffset(l), out, width);
    Eigen::Map<const Eigen::VectorXd> b(params_.data() + biasOffset(l), out);
    bufferB.resize(out);
    bufferB.noalias() = w * *in;
    bufferB += b;
    activateInto(activationOf(l), bufferB, bufferB);
    bufferA.swap(bufferB);
  }
  y = bufferA;
}

}  // namespace sparring
