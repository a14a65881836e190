#pragma once
// Generalized advantage estimation (Schulman et al. 2016) over one env's steps.
// nextValues[t] is V of the state after step t: 0 if the episode terminated there,
// V(final observation) if it was truncated, V(s[t+1]) otherwise (and the bootstrap
// value at the end of the batch). ends[t] cuts the recursion at an episode's end.
#include <vector>

namespace sparring {

void generalizedAdvantages(const std::vector<double>& rewards, const std::vector<double>& values,
                           const std::vector<double>& nextValues, const std::vector<char>& ends, double gamma,
                           double lambda, std::vector<double>& advantages);

}  // namespace sparring
