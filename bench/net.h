#pragma once
#include <CLI/CLI.hpp>

namespace sparring::bench {
// `netmatch`: server and two bots in one process over loopback or a simulated link.
// `snapshot`: snapshot size, quantization (resync) error and codec cost.
void addNetCommands(CLI::App& app);
}  // namespace sparring::bench
