#pragma once
#include <CLI/CLI.hpp>

namespace sparring::bench {
// `netmatch`: server and two bots in one process over loopback or a simulated link.
// `snapshot`: snapshot size, quantization (resync) error and codec cost.
void addNetCommands(CLI::App& app);
// `proxy`: a standing UDP proxy that impairs a link as a profile does.
void addProxyCommand(CLI::App& app);
// `commitment`: the plan commitment's Pareto, one row per setting.
void addCommitmentCommand(CLI::App& app);
}  // namespace sparring::bench
