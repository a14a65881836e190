#pragma once
#include <CLI/CLI.hpp>

namespace sparring::bench {
// `match`: AI commander vs AI commander under the match rules, with live stats.
void addMatchCommand(CLI::App& app);
}  // namespace sparring::bench
