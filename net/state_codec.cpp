#include "net/state_codec.h"

#include <ode/ode.h>

#include <algorithm>
#include <cmath>

#include "net/messages.h"

namespace sparring::net {
namespace {

constexpr double kLinearStep = 1e-3;   // m/s
constexpr double kAngularStep = 5e-3;  // rad/s
constexpr double kQuatScale = 32767.0 * M_SQRT2;

// Smallest three: drop the largest component (sent as an index), make it positive by
// flipping the sign of the whole quaternion, send the others in [-1/sqrt2, 1/sqrt2].
struct SmallestThree {
  uint8_t largest = 0;
  int16_t rest[3] = {0, 0, 0};
  bool operator==(const SmallestThree&) const = default;
};

SmallestThree packNearest(const double q[4]) {
  SmallestThree p;
  for (uint8_t i = 1; i < 4; ++i)
    if (std::abs(q[i]) > std::abs(q[p.largest])) p.largest = i;
  const double sign = q[p.largest] < 0 ? -1.0 : 1.0;
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0, k = 0; i < 4; ++i)
    if (i != p.largest)
      p.rest[k++] = static_cast<int16_t>(std::clamp(std::round(sign * q[i] / norm * kQuatScale), -32767.0, 32767.0));
  return p;
}

bool unpack(const SmallestThree& p, double q[4]) {
  double sum = 0, others[3];
  for (int k = 0; k < 3; ++k) {
    others[k] = p.rest[k] / kQuatScale;
    sum += others[k] * others[k];
  }
  if (p.largest > 3 || sum > 1.0) return false;  // not a unit quaternion's smallest three
  for (int i = 0, k = 0; i < 4; ++i) q[i] = i == p.largest ? std::sqrt(1.0 - sum) : others[k++];
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  for (int i = 0; i < 4; ++i) q[i] /= norm;
  return true;
}

// Packing must be idempotent: the server continues from the decoded state and sends
// it packed again, and a client that decodes other bytes hashes differently. Near a
// tie between the two largest components (a body turned 90 degrees about an axis) the
// decoded quaternion's largest can be the other one; then the rival shrinks by one
// quantum (2e-5) until packing what unpacks gives the same bytes.
SmallestThree pack(const double q[4]) {
  SmallestThree p = packNearest(q);
  for (int attempt = 0; attempt < 8; ++attempt) {
    double decoded[4];
    if (!unpack(p, decoded)) break;
    const SmallestThree again = packNearest(decoded);
    if (again == p || again.largest == p.largest) break;
    const int slot = again.largest - (again.largest > p.largest ? 1 : 0);
    if (p.rest[slot] == 0) break;
    p.rest[slot] += p.rest[slot] > 0 ? -1 : 1;
  }
  return p;
}

template <class Stream>
bool serializeQuaternion(Stream& s, double q[4]) {
  SmallestThree p;
  if constexpr (!Stream::kReading) p = pack(q);
  if (!serializeUint(s, p.largest, 3)) return false;
  for (int16_t& r : p.rest) {
    uint16_t u = static_cast<uint16_t>(r);
    if (!serializeUint(s, u)) return false;
    r = static_cast<int16_t>(u);
  }
  if constexpr (Stream::kReading) {
    // Only the one encoding the writer gives is accepted: a hostile sender must not
    // have two byte strings for one state (they would hash alike and differ on the wire).
    if (!unpack(p, q)) return false;
    return pack(q) == p;
  }
  return true;
}

bool finite(const double* v, int n) {
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

// What the writer refuses to send: the reader could not restore it.
bool encodable(const BodyState& b) {
  const double* q = b.quaternion;
  return finite(b.position, 3) && finite(q, 4) && finite(b.linearVelocity, 3) && finite(b.angularVelocity, 3) &&
         q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] > 1e-12;
}

template <class Stream>
bool serializeBody(Stream& s, BodyState& b) {
  if constexpr (!Stream::kReading)
    if (!encodable(b)) return false;
  for (double& x : b.position)
    if (!serializeFloat(s, x)) return false;
  if (!serializeQuaternion(s, b.quaternion)) return false;
  for (double& v : b.linearVelocity)
    if (!serializeFixed16(s, v, kLinearStep)) return false;
  for (double& w : b.angularVelocity)
    if (!serializeFixed16(s, w, kAngularStep)) return false;
  if constexpr (Stream::kReading) {
    dQuaternion q = {b.quaternion[0], b.quaternion[1], b.quaternion[2], b.quaternion[3]};
    dMatrix3 r;
    dRfromQ(r, q);
    std::copy(r, r + 12, b.rotation);
  }
  return true;
}

}  // namespace

template <class Stream>
bool serializeState(Stream& s, WorldState& state, const Shape& shape) {
  if (!serializeUint(s, state.stepCount)) return false;
  if (!serializeUint(s, state.solverSeed)) return false;
  if constexpr (Stream::kReading) state.bodies.resize(shape.bodies);
  if (static_cast<int>(state.bodies.size()) != shape.bodies) return false;
  for (BodyState& b : state.bodies)
    if (!serializeBody(s, b)) return false;
  if constexpr (!Stream::kReading)
    if (!finite(state.targets.data(), static_cast<int>(state.targets.size()))) return false;
  return serializeAngles(s, state.targets, shape.totalDofs());
}

template bool serializeState(WriteStream&, WorldState&, const Shape&);
template bool serializeState(ReadStream&, WorldState&, const Shape&);

std::optional<WorldState> quantizeState(const WorldState& exact, const Shape& shape) {
  WriteStream w;
  WorldState copy = exact;
  if (!serializeState(w, copy, shape)) return std::nullopt;
  ReadStream r(w.data());
  WorldState out;
  if (!serializeState(r, out, shape)) return std::nullopt;
  return out;
}

StateError stateError(const WorldState& a, const WorldState& b) {
  StateError e;
  const size_t n = std::min(a.bodies.size(), b.bodies.size());
  for (size_t i = 0; i < n; ++i) {
    const BodyState &x = a.bodies[i], &y = b.bodies[i];
    double dot = 0;
    for (int k = 0; k < 4; ++k) dot += x.quaternion[k] * y.quaternion[k];
    e.orientation = std::max(e.orientation, 2 * std::acos(std::min(1.0, std::abs(dot))));
    double dp = 0, dv = 0, dw = 0;
    for (int k = 0; k < 3; ++k) {
      dp += std::pow(x.position[k] - y.position[k], 2);
      dv += std::pow(x.linearVelocity[k] - y.linearVelocity[k], 2);
      dw += std::pow(x.angularVelocity[k] - y.angularVelocity[k], 2);
    }
    e.position = std::max(e.position, std::sqrt(dp));
    e.linearVelocity = std::max(e.linearVelocity, std::sqrt(dv));
    e.angularVelocity = std::max(e.angularVelocity, std::sqrt(dw));
  }
  for (size_t i = 0; i < std::min(a.targets.size(), b.targets.size()); ++i)
    e.target = std::max(e.target, std::abs(a.targets[i] - b.targets[i]));
  return e;
}

double worstPositionError(const WorldState& a, const WorldState& b, size_t first, size_t count) {
  double worst = 0;
  for (size_t i = first; i < first + count && i < a.bodies.size() && i < b.bodies.size(); ++i) {
    double d = 0;
    for (int k = 0; k < 3; ++k) d += std::pow(a.bodies[i].position[k] - b.bodies[i].position[k], 2);
    worst = std::max(worst, std::sqrt(d));
  }
  return worst;
}

}  // namespace sparring::net
