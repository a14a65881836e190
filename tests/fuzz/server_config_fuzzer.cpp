// The server's --config file (CLI11's KEY = VALUE reader over the server's option
// table): a bad key, value or line is a CLI::ParseError naming it, nothing else.
#include <string>

#include "fuzz_support.h"
#include "game/apps/server_options.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const sparring::ServerCommand c = sparring::parseServerConfig(std::string(reinterpret_cast<const char*>(data), size));
    (void)c;
    sparring::fuzz::accepted();
  } catch (const CLI::ParseError&) {
  }
  return 0;
}
