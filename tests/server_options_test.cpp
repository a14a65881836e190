// The server's option table, read from a config file as an operator writes one.
#include <catch2/catch.hpp>
#include <fstream>
#include <sstream>

#include "game/apps/server_options.h"
#include "test_files.h"

using namespace sparring;

TEST_CASE("the sample server config reads as written, and a bad key or value is named", "[server]") {
  std::ifstream in(test::testDataPath("../../deploy/sparring-server.conf"));
  REQUIRE(in);
  std::stringstream text;
  text << in.rdbuf();
  const ServerCommand c = parseServerConfig(text.str());
  CHECK(c.server.name == "A public Sparring ring");
  CHECK(c.server.port == 27960);
  CHECK(c.server.replayDir == "/var/lib/sparring/replays");
  CHECK(c.server.replayKeep == 500);
  CHECK(c.replayMiB == 2048);
  CHECK(c.server.maxPeersPerHost == 4);
  CHECK(c.server.lobbyTimeout == 60);
  CHECK(c.quiet);
  CHECK(c.rounds == 0);  // commented out: the rules' own
  // Whatever the file leaves out keeps the default of the struct that uses it.
  CHECK(c.server.handshakeTimeout == ServerOptions{}.handshakeTimeout);

  const auto error = [](const std::string& config) {
    try {
      parseServerConfig(config);
    } catch (const CLI::ParseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  CHECK_THAT(error("prot = 1\n"), Catch::Contains("prot"));
  CHECK_THAT(error("port = 70000\n"), Catch::Contains("port"));
  CHECK_THAT(error("speed = fast\n"), Catch::Contains("fast"));
}
