#pragma once
// Byte streams for the wire format, in the style of yojimbo: one serialize()
// function per message works for both directions, because WriteStream and ReadStream
// offer the same calls. Reading is bounds-checked everywhere and never asserts: a
// short, long or out-of-range field makes the call return false and the message is
// dropped. Little-endian, no padding, no alignment assumptions.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "net/wire_text.h"

namespace sparring::net {

class WriteStream {
 public:
  static constexpr bool kReading = false;

  bool bits(uint64_t& v, int bytes) {
    for (int i = 0; i < bytes; ++i) data_.push_back(static_cast<uint8_t>(v >> (8 * i)));
    return true;
  }
  bool bytes(const uint8_t* p, size_t n) {
    data_.insert(data_.end(), p, p + n);
    return true;
  }
  const std::vector<uint8_t>& data() const { return data_; }
  std::vector<uint8_t>& data() { return data_; }
  size_t size() const { return data_.size(); }

 private:
  std::vector<uint8_t> data_;
};

class ReadStream {
 public:
  static constexpr bool kReading = true;
  explicit ReadStream(std::span<const uint8_t> data) : data_(data) {}

  bool bits(uint64_t& v, int bytes) {
    if (remaining() < static_cast<size_t>(bytes)) return false;
    v = 0;
    for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(data_[at_ + i]) << (8 * i);
    at_ += bytes;
    return true;
  }
  bool bytes(uint8_t* p, size_t n) {
    if (remaining() < n) return false;
    std::memcpy(p, data_.data() + at_, n);
    at_ += n;
    return true;
  }
  size_t remaining() const { return data_.size() - at_; }
  bool atEnd() const { return at_ == data_.size(); }

 private:
  std::span<const uint8_t> data_;
  size_t at_ = 0;
};

// Unsigned integers of 1, 2, 4 or 8 bytes; reading checks the value against `max`.
template <class Stream, class T>
bool serializeUint(Stream& s, T& v, uint64_t max = UINT64_MAX) {
  uint64_t u = static_cast<uint64_t>(v);
  if (!s.bits(u, sizeof(T))) return false;
  if (u > max) return false;
  v = static_cast<T>(u);
  return true;
}

template <class Stream>
bool serializeBool(Stream& s, bool& v) {
  uint8_t b = v ? 1 : 0;
  if (!serializeUint(s, b, 1)) return false;
  v = b != 0;
  return true;
}

template <class Stream>
bool serializeInt32(Stream& s, int32_t& v, int32_t lo, int32_t hi) {
  uint32_t u = static_cast<uint32_t>(v);
  if (!serializeUint(s, u)) return false;
  v = static_cast<int32_t>(u);
  return v >= lo && v <= hi;
}

// A double sent as a float32; reading refuses NaN and infinities.
template <class Stream>
bool serializeFloat(Stream& s, double& v) {
  float f = static_cast<float>(v);
  uint32_t u;
  std::memcpy(&u, &f, 4);
  if (!serializeUint(s, u)) return false;
  std::memcpy(&f, &u, 4);
  if (!std::isfinite(f)) return false;
  v = f;
  return true;
}

// A double with every bit (files that must reproduce a simulation); reading refuses
// NaN and infinities.
template <class Stream>
bool serializeExact(Stream& s, double& v) {
  uint64_t u;
  std::memcpy(&u, &v, 8);
  if (!serializeUint(s, u)) return false;
  std::memcpy(&v, &u, 8);
  return std::isfinite(v);
}

// A double quantized to int16 steps of `step`, saturating at the int16 range when written.
template <class Stream>
bool serializeFixed16(Stream& s, double& v, double step) {
  int16_t q = 0;
  if constexpr (!Stream::kReading) {
    const double scaled = std::isfinite(v) ? std::round(v / step) : 0.0;
    q = static_cast<int16_t>(std::clamp(scaled, -32767.0, 32767.0));
  }
  uint16_t u = static_cast<uint16_t>(q);
  if (!serializeUint(s, u)) return false;
  q = static_cast<int16_t>(u);
  if (q == INT16_MIN) return false;  // never written
  v = q * step;
  return true;
}

// Joint angles and targets: radians in steps of 1e-4 (joint limits are within +-170 deg).
constexpr double kAngleStep = 1e-4;
template <class Stream>
bool serializeAngle(Stream& s, double& v) { return serializeFixed16(s, v, kAngleStep); }

// Text as wire_text.h says (clean UTF-8: it goes into logs and onto screens); the
// writer cuts it at maxLength bytes on a whole code point.
template <class Stream>
bool serializeString(Stream& s, std::string& v, size_t maxLength) {
  const std::string_view sent = truncateUtf8(v, maxLength);
  uint8_t n = static_cast<uint8_t>(sent.size());
  if (!serializeUint(s, n, maxLength)) return false;
  if constexpr (Stream::kReading) {
    v.assign(n, '\0');
    if (!s.bytes(reinterpret_cast<uint8_t*>(v.data()), n)) return false;
    return isCleanWireText(v);
  } else {
    return s.bytes(reinterpret_cast<const uint8_t*>(sent.data()), n);
  }
}

// A vector whose length the reader knows in advance (from the scene); values as angles.
template <class Stream>
bool serializeAngles(Stream& s, std::vector<double>& v, size_t count) {
  if constexpr (Stream::kReading) v.assign(count, 0.0);
  if (v.size() != count) return false;
  for (double& x : v)
    if (!serializeAngle(s, x)) return false;
  return true;
}

}  // namespace sparring::net
