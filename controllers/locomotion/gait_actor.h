#pragma once
// FDI-MCTS's online actor: a network from the planner's state vector to the control it
// executed, trained on the latest executed (state, control) pairs while the planner
// keeps running. Released code: 5 x 100 BSELU, Adam 1e-4, gradient clip 0.1, dropout
// 0.1, a FIFO of 2000 pairs with 10 % held out, minibatch min(N/10, 100), 5 epochs per
// training call. Here: Swish (our MLP has no BSELU), no dropout.
//
// Asynchronous but deterministic: beginTraining() copies the data and the network and
// trains them on a thread; finishTraining() (called a fixed number of control steps
// later) waits for it and swaps the result in. The planner never waits unless the
// training is slower than that many steps, and the result never depends on timing.
#include <Eigen/Core>
#include <deque>
#include <random>
#include <thread>
#include <vector>

#include "controllers/learning/adam.h"
#include "controllers/learning/mlp.h"

namespace sparring {

struct GaitActorOptions {
  bool enabled = true;
  int hiddenLayers = 5, hiddenWidth = 100;
  double learningRate = 1e-4;
  double gradientClip = 0.1;
  int memory = 2000;          // executed pairs kept (FIFO)
  double holdout = 0.1;       // share of them for validation
  int epochs = 5;             // per training call
  int maxMinibatch = 100;
  int trainEvery = 30;        // control steps between training calls (one is in flight at a time)
  int minSamples = 200;       // no training before this many pairs
};

class GaitActor {
 public:
  GaitActor(int stateSize, int controlSize, GaitActorOptions settings, uint64_t seed);
  ~GaitActor();
  GaitActor(const GaitActor&) = delete;
  GaitActor& operator=(const GaitActor&) = delete;

  void record(const std::vector<double>& state, const std::vector<double>& control);
  // Called once per control step: swaps a finished job in, starts the next one.
  void tick();
  bool ready() const { return trained_; }  // at least one training call has finished
  void predict(const double* state, double* control) const;

  double validationLoss() const { return validationLoss_; }  // mean squared error, rad^2
  int trainingCalls() const { return calls_; }
  double trainingSeconds() const { return trainingSeconds_; }  // wall time spent in training threads

 private:
  struct Job {
    Mlp net;
    Adam adam;
    Eigen::MatrixXd states, controls;  // columns are samples
    double validation = 0, seconds = 0;
  };
  static void train(Job& job, const GaitActorOptions& s, uint64_t seed);
  void finishTraining();

  int stateSize_, controlSize_;
  GaitActorOptions settings_;
  uint64_t seed_;
  Mlp net_;
  Adam adam_;
  std::deque<std::vector<double>> states_, controls_;
  std::unique_ptr<Job> job_;
  std::thread worker_;
  long steps_ = 0;
  bool trained_ = false;
  int calls_ = 0;
  double validationLoss_ = 0, trainingSeconds_ = 0;
};

}  // namespace sparring
