#pragma once
// sparring-server's options, declared once: the command line, a --config file and the
// fuzz target of that file all read this table. Each default lives in the struct that
// uses the value (ServerOptions, ContentOptions); the table only names and bounds it.
#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "game/content_options.h"
#include "game/net/match_server.h"

namespace sparring {

struct ServerCommand {
  ServerOptions server;
  ContentOptions content;
  int rounds = 0;                 // 0: the rules' own
  double roundSeconds = 0;        // 0: the rules' own
  bool quiet = false;
  std::string passwordFile;       // read after parsing (net::readPasswordFile)
  uint64_t replayMiB = ServerOptions{}.replayMaxBytes >> 20;
  std::string statusOf;           // --status: ask, do not serve
  double statusSeconds = 2;
};

// Declares every option of the command on app, bound to c.
void declareServerOptions(CLI::App& app, ServerCommand& c);

// The options a --config file's text gives (KEY = VALUE lines, the flags' names), the
// rest at their defaults; throws CLI::ParseError naming the key or value at fault.
ServerCommand parseServerConfig(const std::string& text);

}  // namespace sparring
