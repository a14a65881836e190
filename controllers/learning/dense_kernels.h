#pragma once
// Single-precision kernels of a dense layer's batch forward and backward pass, the
// learning update's inner loops. Two implementations of one contract: AVX2 with FMA,
// chosen at run time where the CPU has it, and portable C++ otherwise (or with
// SPARRING_SIMD=portable in the environment). Each gives the same bits on every call
// and at every thread count (each output element is one fixed sum), but the two do not
// give the same bits as each other.
//
// Layouts: a batch is feature-major, `features x n` row-major (x[f * n + j] is feature
// f of sample j), so that the vector lanes run along the batch. A layer's weights are
// `out x in` column-major, as the MLP's flat parameter vector stores them.
#include <string>

#include "controllers/learning/mlp.h"

namespace sparring::dense {

// y (out x n) = W (out x in) x (in x n) + b (b may be null).
void affine(const float* w, const float* b, const float* x, float* y, int out, int in, int n);
// dx (in x n) = W^T d, with W (out x in) and d (out x n).
void backpropagate(const float* w, const float* d, float* dx, int out, int in, int n);
// gw (out x in, column-major) += d x^T and gb (out) += d's row sums, with d (out x n), x (in x n).
void accumulateGradient(const float* d, const float* x, float* gw, float* gb, int out, int in, int n);
// y = f(z) for count values (y may be z).
void activate(Activation f, const float* z, float* y, long count);
// d *= f'(z), given y = f(z).
void multiplyDerivative(Activation f, const float* z, const float* y, float* d, long count);

// "avx2+fma" or "portable": what the calls above run.
const char* kernelName();
// Forces one implementation (tests compare them); false if this CPU cannot run it.
bool selectKernels(const std::string& name);

}  // namespace sparring::dense
