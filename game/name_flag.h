#pragma once
// A name given on a command line (a player's, a server's), checked as the wire will:
// at most kMaxNameLength bytes of clean UTF-8 (net/wire_text.h). Refused at start with
// the reason, instead of being cut or refused by the other side later.
#include <CLI/CLI.hpp>
#include <string>

#include "net/messages.h"
#include "net/wire_text.h"

namespace sparring {

inline CLI::Validator wireNameCheck() {
  return CLI::Validator(
      [](std::string& name) -> std::string {
        if (name.size() > net::kMaxNameLength)
          return "is " + std::to_string(name.size()) + " bytes long, at most " + std::to_string(net::kMaxNameLength) + " fit";
        const std::string problem = net::wireTextProblem(name);
        return problem.empty() ? std::string() : "has " + problem;
      },
      "NAME");
}

}  // namespace sparring
