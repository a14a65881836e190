#include "game/client/sound_synth.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace sparring::client {
namespace {

std::vector<int16_t> toPcm(const std::vector<double>& x, double peak) {
  double top = 0;
  for (double v : x) top = std::max(top, std::abs(v));
  std::vector<int16_t> out(x.size());
  const double scale = top > 0 ? peak * 32767 / top : 0;
  for (size_t i = 0; i < x.size(); ++i) out[i] = static_cast<int16_t>(std::lround(x[i] * scale));
  return out;
}

}  // namespace

std::vector<int16_t> punchThump(double strength, int rate, uint64_t seed) {
  strength = std::clamp(strength, 0.0, 1.0);
  const double seconds = 0.16 + 0.08 * strength;
  const size_t n = static_cast<size_t>(seconds * rate);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> white(-1, 1);
  std::vector<double> x(n);
  double phase = 0, noise = 0;
  for (size_t i = 0; i < n; ++i) {
    const double t = double(i) / rate;
    const double f = (110 - 40 * strength) * (1 + 1.5 * std::exp(-t / 0.02));  // a falling body thud
    phase += 2 * M_PI * f / rate;
    noise += 0.25 * (white(rng) - noise);  // one-pole low-pass: a slap, not a hiss
    const double body = std::sin(phase) * std::exp(-t / (0.05 + 0.04 * strength));
    const double slap = noise * std::exp(-t / 0.012);
    const double attack = std::min(1.0, t / 0.002);
    x[i] = attack * (body + 0.8 * slap);
  }
  return toPcm(x, 0.45 + 0.5 * strength);
}

std::vector<int16_t> roundBell(int rate) {
  const double seconds = 1.6;
  const size_t n = static_cast<size_t>(seconds * rate);
  // A struck bell's partials (ratios to the hum) and how long each rings.
  const double base = 440, ratios[5] = {0.5, 1.0, 1.19, 1.56, 2.0}, decay[5] = {1.2, 0.9, 0.6, 0.45, 0.3};
  std::vector<double> x(n, 0);
  for (int strike = 0; strike < 2; ++strike)  // ding-ding
    for (size_t i = static_cast<size_t>(strike * 0.22 * rate); i < n; ++i) {
      const double t = double(i) / rate - strike * 0.22;
      for (int k = 0; k < 5; ++k) x[i] += std::sin(2 * M_PI * base * ratios[k] * t) * std::exp(-t / decay[k]) / (k + 1);
    }
  return toPcm(x, 0.7);
}

}  // namespace sparring::client
