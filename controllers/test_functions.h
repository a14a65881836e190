#pragma once
// Standard optimizer benchmark functions (minimum 0 at the origin, Rosenbrock at 1),
// shared by the tests and `sparring-bench optimize`.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace sparring {

enum class TestFunction { Sphere, Ellipsoid, Rosenbrock, Rastrigin, Cigar, Tablet };

TestFunction parseTestFunction(const std::string& name);
const char* testFunctionName(TestFunction f);
std::vector<std::string> testFunctionNames();

double evaluate(TestFunction f, const Eigen::Ref<const Eigen::VectorXd>& x);

}  // namespace sparring
