#pragma once
#include <CLI/CLI.hpp>

namespace sparring::bench {
// `optimize`: one optimizer on one test function, evaluations to target.
void addOptimizeCommand(CLI::App& app);
// `overhead`: time per generation excluding the objective, optionally against pycma.
void addOverheadCommand(CLI::App& app);
}  // namespace sparring::bench
