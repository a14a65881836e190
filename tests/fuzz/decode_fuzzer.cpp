// The packet decoder: anything it decodes re-encodes to the very same bytes (one
// encoding per message, so nothing can be smuggled in a second form) within the
// packet limit.
//   build-fuzz/tests/sparring-fuzz-decode -max_total_time=600 tests/data/net_corpus
#include <vector>

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::vector<uint8_t> bytes(data, data + size);  // exact size: ASan sees over-reads
  auto m = sparring::net::decode(bytes, sparring::fuzz::ringShape());
  if (!m) return 0;
  sparring::fuzz::accepted();
  const std::vector<uint8_t> again = sparring::net::encode(*m, sparring::fuzz::ringShape());
  if (again.size() > sparring::net::kMaxPacketBytes || again != bytes) std::abort();
  return 0;
}
