#pragma once
// How every headless binary's main() ends: CLI11's own message and code for a bad
// command line, exit 2 for a bad asset or data file (the message names it), exit 1 for
// any other failure, always as "PROGRAM: message" on stderr and never as a crash.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "engine/asset_error.h"

namespace sparring {

// Runs body (parse and work) and turns what it throws into an exit code.
template <class Body>
int runCommandLine(CLI::App& app, const char* program, Body&& body) {
  try {
    body();
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const AssetError& e) {
    std::fprintf(stderr, "%s: %s\n", program, e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return 1;
  }
  return 0;
}

}  // namespace sparring
