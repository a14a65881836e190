// The lab's files (cycle.json, policy.json, exploration files) read from a path: a
// broken one is a clear exception (AssetError or runtime_error), never a crash.
// The first byte picks the loader.
#include <exception>

#include "controllers/learning/policy_file.h"
#include "controllers/llc/exploration.h"
#include "controllers/locomotion/cycle.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const sparring::fuzz::MemoryFile file(data + 1, size - 1);
  try {
    switch (data[0] % 3) {
      case 0: sparring::loadCycle(file.path()); break;
      case 1: sparring::loadPolicy(file.path()); break;
      case 2: sparring::loadExploration(file.path()); break;
    }
    sparring::fuzz::accepted();
  } catch (const std::exception&) {
  }
  return 0;
}
