#pragma once
// The Hessian of a landscape's cost at a point by central finite differences, on all
// parameters or on k of them chosen at random (a principal submatrix: its diagonal
// share means the same thing, and its eigenvalues interlace the full matrix's, so its
// condition number is a lower bound of the full one's). What Publication IV reads
// from it: the eigenvalues, the condition number kappa = max|l| / min|l| (large:
// ill-conditioned) and how diagonal it is (the share of its squared Frobenius mass
// on the diagonal; 1: separable, the parameters act independently).
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "controllers/landscape/slice.h"

namespace sparring {

struct HessianOptions {
  int coordinates = 0;   // k parameters (0: all)
  double step = 1e-2;    // h, in units of the problem's scale / sqrt(n) (one "typical element")
  uint64_t seed = 1;     // which k
  long maxEvaluations = 2'000'000;
};

struct HessianReport {
  std::vector<int> coordinates;  // the parameters the matrix is over
  Eigen::MatrixXd matrix;
  Eigen::VectorXd eigenvalues;   // ascending
  double conditionNumber = 0, diagonalShare = 0, step = 0;
  // max|l| / median|l|: away from an optimum an eigenvalue near zero makes kappa
  // arbitrary, this spread is not (our addition, reported beside kappa).
  double spreadToMedian = 0;
  int negativeEigenvalues = 0;
  long evaluations = 0;
};

// Throws std::invalid_argument when the evaluations would exceed the limit (2 k^2 + 1).
HessianReport finiteDifferenceHessian(const LandscapeProblem& p, const Eigen::VectorXd& at, const HessianOptions& s,
                                      RolloutPool& pool);
// The analysis part alone (tests pin it on known matrices).
void analyseHessian(HessianReport& r);

}  // namespace sparring
