#include "controllers/test_functions.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace sparring {

namespace {
struct Named {
  TestFunction f;
  const char* name;
};
constexpr Named kFunctions[] = {{TestFunction::Sphere, "sphere"},       {TestFunction::Ellipsoid, "ellipsoid"},
                                {TestFunction::Rosenbrock, "rosenbrock"}, {TestFunction::Rastrigin, "rastrigin"},
                                {TestFunction::Cigar, "cigar"},           {TestFunction::Tablet, "tablet"}};
}  // namespace

TestFunction parseTestFunction(const std::string& name) {
  for (const auto& f : kFunctions)
    if (name == f.name) return f.f;
  throw std::invalid_argument("unknown function '" + name + "'");
}

const char* testFunctionName(TestFunction f) {
  for (const auto& k : kFunctions)
    if (k.f == f) return k.name;
  return "?";
}

std::vector<std::string> testFunctionNames() {
  std::vector<std::string> out;
  for (const auto& f : kFunctions) out.push_back(f.name);
  return out;
}

double evaluate(TestFunction f, const Eigen::Ref<const Eigen::VectorXd>& x) {
  const int n = static_cast<int>(x.size());
  double s = 0;
  switch (f) {
    case TestFunction::Sphere: return x.squaredNorm();
    case TestFunction::Ellipsoid:  // condition number 1e6
      for (int i = 0; i < n; ++i) s += std::pow(1e6, n > 1 ? double(i) / (n - 1) : 0.0) * x[i] * x[i];
      return s;
    case TestFunction::Rosenbrock:
      for (int i = 0; i + 1 < n; ++i) {
        const double a = x[i] * x[i] - x[i + 1], b = x[i] - 1;
        s += 100 * a * a + b * b;
      }
      return s;
    case TestFunction::Rastrigin:
      for (int i = 0; i < n; ++i) s += x[i] * x[i] - 10 * std::cos(2 * std::numbers::pi * x[i]);
      return 10.0 * n + s;
    case TestFunction::Cigar: return x[0] * x[0] + 1e6 * x.tail(n - 1).squaredNorm();
    case TestFunction::Tablet: return 1e6 * x[0] * x[0] + x.tail(n - 1).squaredNorm();
  }
  return 0;
}

}  // namespace sparring
