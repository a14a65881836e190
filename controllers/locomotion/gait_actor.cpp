#include "controllers/locomotion/gait_actor.h"

#include <algorithm>
#include <chrono>
#include <numeric>

namespace sparring {

GaitActor::GaitActor(int stateSize, int controlSize, GaitActorOptions settings, uint64_t seed)
    : stateSize_(stateSize), controlSize_(controlSize), settings_(settings), seed_(seed) {
  std::vector<int> widths{stateSize};
  for (int l = 0; l < settings_.hiddenLayers; ++l) widths.push_back(settings_.hiddenWidth);
  widths.push_back(controlSize);
  net_ = Mlp(widths, Activation::Swish);
  std::mt19937_64 rng(seed);
  net_.initOrthogonal(rng, 1.0, 0.01);
  adam_ = Adam(net_.parameterCount(), AdamOptions{settings_.learningRate});
}

GaitActor::~GaitActor() {
  if (worker_.joinable()) worker_.join();
}

void GaitActor::record(const std::vector<double>& state, const std::vector<double>& control) {
  states_.push_back(state);
  controls_.push_back(control);
  while (static_cast<int>(states_.size()) > settings_.memory) states_.pop_front(), controls_.pop_front();
}

void GaitActor::predict(const double* state, double* control) const {
  thread_local Eigen::VectorXd y;
  y.resize(controlSize_);
  net_.infer(Eigen::Map<const Eigen::VectorXd>(state, stateSize_), y);
  std::copy(y.data(), y.data() + controlSize_, control);
}

void GaitActor::finishTraining() {
  if (!worker_.joinable()) return;
  worker_.join();
  net_ = std::move(job_->net);
  adam_ = std::move(job_->adam);
  validationLoss_ = job_->validation;
  trainingSeconds_ += job_->seconds;
  job_.reset();
  trained_ = true;
  ++calls_;
}

void GaitActor::tick() {
  if (!settings_.enabled) return;
  ++steps_;
  if (steps_ % settings_.trainEvery != 0) return;
  // A job started trainEvery steps ago is due now, whether or not it has finished.
  finishTraining();
  const int n = static_cast<int>(states_.size());
  if (n < settings_.minSamples) return;
  job_ = std::make_unique<Job>();
  job_->net = net_;
  job_->adam = adam_;
  job_->states.resize(stateSize_, n);
  job_->controls.resize(controlSize_, n);
  for (int i = 0; i < n; ++i) {
    job_->states.col(i) = Eigen::Map<const Eigen::VectorXd>(states_[i].data(), stateSize_);
    job_->controls.col(i) = Eigen::Map<const Eigen::VectorXd>(controls_[i].data(), controlSize_);
  }
  worker_ = std::thread(&GaitActor::train, std::ref(*job_), settings_, seed_ + static_cast<uint64_t>(steps_));
}

void GaitActor::train(Job& job, const GaitActorOptions& s, uint64_t seed) {
  const auto start = std::chrono::steady_clock::now();
  std::mt19937_64 rng(seed);
  const int n = static_cast<int>(job.states.cols());
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng);
  const int held = std::max(1, static_cast<int>(n * s.holdout));
  const int trainCount = n - held;
  const int batch = std::clamp(trainCount / 10, 1, s.maxMinibatch);
  job.net.setPrecision(Precision::Single);  // the batch passes in float: several times faster
  Eigen::VectorXd grad(job.net.parameterCount());
  Eigen::MatrixXd x, y;
  for (int epoch = 0; epoch < s.epochs; ++epoch) {
    std::shuffle(order.begin(), order.begin() + trainCount, rng);
    for (int from = 0; from + batch <= trainCount; from += batch) {
      x.resize(job.states.rows(), batch);
      y.resize(job.controls.rows(), batch);
      for (int b = 0; b < batch; ++b) x.col(b) = job.states.col(order[from + b]), y.col(b) = job.controls.col(order[from + b]);
      const Eigen::MatrixXd& out = job.net.forward(x);
      const Eigen::MatrixXd dOut = 2.0 * (out - y) / static_cast<double>(batch * y.rows());
      grad.setZero();
      job.net.backward(dOut, grad);
      clipGradientNorm({&grad}, s.gradientClip);
      job.adam.step(job.net.parameters(), grad);
    }
  }
  x.resize(job.states.rows(), held);
  y.resize(job.controls.rows(), held);
  for (int b = 0; b < held; ++b) x.col(b) = job.states.col(order[trainCount + b]), y.col(b) = job.controls.col(order[trainCount + b]);
  job.validation = (job.net.forward(x) - y).squaredNorm() / static_cast<double>(held * y.rows());
  job.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace sparring
