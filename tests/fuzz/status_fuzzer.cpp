// Status datagrams, both ways: a query the server reads, an answer a client reads.
// An answer never outgrows a query (no amplification).
#include <span>
#include <vector>

#include "fuzz_support.h"
#include "net/status_query.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace sparring::net;
  const std::vector<uint8_t> bytes(data, data + size);
  looksLikeStatusDatagram(bytes);
  if (auto nonce = decodeStatusQuery(bytes)) {
    sparring::fuzz::accepted();
    ServerStatus s;
    s.name = std::string(200, 'n');
    if (encodeStatus(s, *nonce).size() > kStatusQueryBytes) std::abort();
  }
  // The nonce the answer echoes, where it sits (after the magic and the format), so that
  // the decoder gets past its check (a nonce read from elsewhere never matched).
  const uint32_t nonce = size >= 14 ? data[10] | data[11] << 8 | data[12] << 16 | static_cast<uint32_t>(data[13]) << 24 : 0;
  if (auto status = decodeStatus(bytes, nonce)) {
    sparring::fuzz::accepted();
    if (encodeStatus(*status, nonce).size() > kStatusQueryBytes) std::abort();
    statusSummary(*status);
  }
  return 0;
}
