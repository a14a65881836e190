#include "controllers/landscape/hessian.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>
#include <stdexcept>

namespace sparring {

void analyseHessian(HessianReport& r) {
  const Eigen::MatrixXd h = 0.5 * (r.matrix + r.matrix.transpose());
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(h, Eigen::EigenvaluesOnly);
  r.eigenvalues = eig.eigenvalues();
  const Eigen::ArrayXd magnitude = r.eigenvalues.array().abs();
  r.conditionNumber = magnitude.minCoeff() > 0 ? magnitude.maxCoeff() / magnitude.minCoeff() : INFINITY;
  std::vector<double> sorted(magnitude.begin(), magnitude.end());
  std::sort(sorted.begin(), sorted.end());
  const size_t n = sorted.size();
  const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
  r.spreadToMedian = median > 0 ? magnitude.maxCoeff() / median : INFINITY;
  r.negativeEigenvalues = static_cast<int>((r.eigenvalues.array() < 0).count());
  const double total = h.squaredNorm();
  r.diagonalShare = total > 0 ? h.diagonal().squaredNorm() / total : 1.0;
}

HessianReport finiteDifferenceHessian(const LandscapeProblem& p, const Eigen::VectorXd& at, const HessianOptions& s,
                                      RolloutPool& pool) {
  const int n = p.dimension;
  if (at.size() != n) throw std::invalid_argument("the Hessian's point has the wrong dimension");
  if (!(s.step > 0)) throw std::invalid_argument("the Hessian's step must be positive");
  HessianReport r;
  r.coordinates.resize(n);
  std::iota(r.coordinates.begin(), r.coordinates.end(), 0);
  if (s.coordinates > 0 && s.coordinates < n) {
    std::mt19937_64 rng(s.seed);
    std::shuffle(r.coordinates.begin(), r.coordinates.end(), rng);
    r.coordinates.resize(s.coordinates);
    std::sort(r.coordinates.begin(), r.coordinates.end());
  }
  const int k = static_cast<int>(r.coordinates.size());
  const long evaluations = 2L * k * k + 1;
  if (evaluations > s.maxEvaluations)
    throw std::invalid_argument("a Hessian over " + std::to_string(k) + " parameters takes " + std::to_string(evaluations) +
                                " evaluations (limit " + std::to_string(s.maxEvaluations) +
                                "): take fewer with --hessian-coords");
  const double h = s.step * p.scale / std::sqrt(static_cast<double>(n));
  r.step = h;
  // The points: the centre, +-h along each axis, and the four corners of each pair.
  struct Offset { int a, b; double sa, sb; };
  std::vector<Offset> points{{-1, -1, 0, 0}};
  for (int i = 0; i < k; ++i) points.push_back({i, -1, +1, 0}), points.push_back({i, -1, -1, 0});
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j)
      for (double si : {+1.0, -1.0})
        for (double sj : {+1.0, -1.0}) points.push_back({i, j, si, sj});
  std::vector<double> f(points.size());
  WorkerObjectives objectives(p, pool.threads());
  pool.run(static_cast<int>(points.size()), [&](int q, int worker) {
    Eigen::VectorXd x = at;
    const Offset& o = points[q];
    if (o.a >= 0) x[r.coordinates[o.a]] += o.sa * h;
    if (o.b >= 0) x[r.coordinates[o.b]] += o.sb * h;
    f[q] = objectives.at(worker).cost(x);
  });
  r.evaluations = static_cast<long>(points.size());
  r.matrix.resize(k, k);
  const double f0 = f[0];
  for (int i = 0; i < k; ++i) r.matrix(i, i) = (f[1 + 2 * i] - 2 * f0 + f[2 + 2 * i]) / (h * h);
  size_t q = 1 + 2 * k;
  for (int i = 0; i < k; ++i)
    for (int j = i + 1; j < k; ++j, q += 4) {
      const double v = (f[q] - f[q + 1] - f[q + 2] + f[q + 3]) / (4 * h * h);  // ++, +-, -+, --
      r.matrix(i, j) = r.matrix(j, i) = v;
    }
  analyseHessian(r);
  return r;
}

}  // namespace sparring
