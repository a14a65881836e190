#include "game/net/net_common.h"

#include <cstdio>
#include <ctime>

namespace sparring {

const char* gameVersion() { return SPARRING_VERSION; }

LogSink stderrLog(const std::string& prefix) {
  return [prefix](const std::string& line) {
    char stamp[32];
    const std::time_t t = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%H:%M:%S", std::localtime(&t));
    std::fprintf(stderr, "%s %s: %s\n", stamp, prefix.c_str(), line.c_str());
  };
}

}  // namespace sparring
