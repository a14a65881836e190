#include "game/net/net_common.h"

#include <cstdio>
#include <ctime>
#include <fstream>
#include <sstream>

namespace sparring {

const char* gameVersion() { return SPARRING_VERSION; }

namespace {
void mixFile(uint64_t& h, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  const std::string bytes = in ? text.str() : "missing:" + path;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
}
}  // namespace

uint64_t contentHash(const SceneDef& scene, const std::string& rulesPath) {
  uint64_t h = 14695981039346656037ull;
  mixFile(h, scene.sourceFile);
  for (const auto& c : scene.characters) mixFile(h, c.def.sourceFile);
  mixFile(h, rulesPath);
  return h;
}

LogSink stderrLog(const std::string& prefix) {
  return [prefix](const std::string& line) {
    char stamp[32];
    const std::time_t t = std::time(nullptr);
    std::strftime(stamp, sizeof stamp, "%H:%M:%S", std::localtime(&t));
    std::fprintf(stderr, "%s %s: %s\n", stamp, prefix.c_str(), line.c_str());
  };
}

}  // namespace sparring
