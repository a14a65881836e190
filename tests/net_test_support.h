#pragma once
// Shared by the network tests: a monotonic clock in seconds (the time the server and
// players are given) and a log sink that drops everything.
#include <chrono>
#include <string>

#include "game/net/net_common.h"

namespace sparring::test {

inline double now() {
  static const auto start = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

inline const LogSink kQuiet = [](const std::string&) {};

}  // namespace sparring::test
