#include "controllers/learning/gae.h"

#include <stdexcept>

namespace sparring {

void generalizedAdvantages(const std::vector<double>& rewards, const std::vector<double>& values,
                           const std::vector<double>& nextValues, const std::vector<char>& ends, double gamma,
                           double lambda, std::vector<double>& advantages) {
  const size_t n = rewards.size();
  if (values.size() != n || nextValues.size() != n || ends.size() != n) throw std::invalid_argument("GAE: lengths differ");
  advantages.assign(n, 0.0);
  double next = 0;
  for (size_t i = n; i-- > 0;) {
    const double delta = rewards[i] + gamma * nextValues[i] - values[i];
    next = delta + (ends[i] ? 0.0 : gamma * lambda * next);
    advantages[i] = next;
  }
}

}  // namespace sparring
