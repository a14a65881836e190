// Replay files: decoding refuses what it cannot trust with a ReplayError, nothing else.
#include <vector>

#include "fuzz_support.h"
#include "game/replay.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const sparring::Replay r = sparring::decodeReplay(std::vector<uint8_t>(data, data + size), "fuzz.replay");
    if (sparring::encodeReplay(r).size() != size) std::abort();  // what decodes is one whole file
    sparring::fuzz::accepted();
  } catch (const sparring::ReplayError&) {
  }
  return 0;
}
