// libFuzzer target for the packet decoder (build with -DSPARRING_FUZZ=ON and clang):
//   build-fuzz/tests/sparring-net-fuzz tests/data/net_corpus
// Anything it decodes must re-encode within the packet limit. CI replays the corpus
// without the fuzzer ("the fuzz corpus replays without a crash").
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "engine/scene_def.h"
#include "engine/world.h"
#include "game/match_core.h"
#include "net/messages.h"

namespace {
const sparring::net::Shape& ringShape() {
  static const sparring::net::Shape shape = [] {
    sparring::World world(sparring::loadScene(sparring::assetPath("scenes/ring.json")));
    return sparring::MatchCore::shapeOf(world);
  }();
  return shape;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);  // exact size: ASan sees over-reads
  auto m = sparring::net::decode(bytes, ringShape());
  if (m && sparring::net::encode(*m, ringShape()).size() > sparring::net::kMaxPacketBytes) std::abort();
  return 0;
}
