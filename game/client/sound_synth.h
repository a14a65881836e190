#pragma once
// The client's sounds, synthesized rather than shipped: a punch's thump (a low sine
// sweep under a burst of filtered noise, louder and lower for harder hits) and the
// round bell (inharmonic partials of a struck bell, ringing out). Mono 16-bit PCM.
#include <cstdint>
#include <vector>

namespace sparring::client {

// strength in [0, 1]; deterministic for a seed.
std::vector<int16_t> punchThump(double strength, int sampleRate, uint64_t seed = 1);
std::vector<int16_t> roundBell(int sampleRate);

}  // namespace sparring::client
