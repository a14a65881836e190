#include "net/cpace.h"

#include <sodium.h>

#include <stdexcept>
#include <string_view>

namespace sparring::net::cpace {
namespace {

static_assert(crypto_core_ristretto255_HASHBYTES == 64 && crypto_core_ristretto255_BYTES == 32);
static_assert(crypto_hash_sha512_BYTES == 64 && crypto_auth_hmacsha512_BYTES == 64);

constexpr size_t kSha512BlockBytes = 128;

void append(Bytes& out, View data) { out.insert(out.end(), data.begin(), data.end()); }

}  // namespace

void ensureSodium() {
  static const bool ready = sodium_init() >= 0;
  if (!ready) throw std::runtime_error("libsodium could not be initialised");
}

Bytes prependLen(View data) {
  Bytes out;
  size_t length = data.size();
  do {
    out.push_back(static_cast<uint8_t>(length < 128 ? length : (length & 0x7f) | 0x80));
    length >>= 7;
  } while (length != 0);
  append(out, data);
  return out;
}

Bytes lvCat(std::initializer_list<View> parts) {
  Bytes out;
  for (View p : parts) append(out, prependLen(p));
  return out;
}

Bytes generatorString(View dsi, View prs, View ci, View sid) {
  const size_t used = prependLen(prs).size() + prependLen(dsi).size() + 1;
  const Bytes zeros(used < kSha512BlockBytes ? kSha512BlockBytes - used : 0, 0);
  return lvCat({dsi, prs, zeros, ci, sid});
}

Point calculateGenerator(View prs, View ci, View sid) {
  ensureSodium();
  const Bytes s = generatorString(bytesOf(kDsi), prs, ci, sid);
  uint8_t hash[crypto_hash_sha512_BYTES];
  crypto_hash_sha512(hash, s.data(), s.size());
  Point g;
  crypto_core_ristretto255_from_hash(g.data(), hash);
  sodium_memzero(hash, sizeof hash);
  return g;
}

Scalar sampleScalar() {
  ensureSodium();
  Scalar y;
  do {
    randombytes_buf(y.data(), y.size());
    y[31] &= 0x0f;  // group_size_bits = 252
  } while (sodium_is_zero(y.data(), y.size()));
  return y;
}

std::optional<Point> scalarMult(const Scalar& y, const Point& g) { return scalarMultVfy(y, g); }

std::optional<Point> scalarMultVfy(const Scalar& y, const Point& X) {
  ensureSodium();
  Point out;
  // libsodium refuses an encoding that does not decode, and a product that is the identity.
  if (crypto_scalarmult_ristretto255(out.data(), y.data(), X.data()) != 0) return std::nullopt;
  return out;
}

Key intermediateKey(View sid, const Point& K, const Point& Ya, View ADa, const Point& Yb, View ADb) {
  ensureSodium();
  Bytes dsi;
  append(dsi, bytesOf(kDsi));
  append(dsi, bytesOf("_ISK"));
  Bytes m = lvCat({dsi, sid, K});
  append(m, lvCat({Ya, ADa}));
  append(m, lvCat({Yb, ADb}));
  Key isk;
  crypto_hash_sha512(isk.data(), m.data(), m.size());
  sodium_memzero(m.data(), m.size());
  return isk;
}

Key macKey(View sid, const Key& isk) {
  ensureSodium();
  crypto_hash_sha512_state state;
  crypto_hash_sha512_init(&state);
  const View label = bytesOf("CPaceMac");
  crypto_hash_sha512_update(&state, label.data(), label.size());
  crypto_hash_sha512_update(&state, sid.data(), sid.size());
  crypto_hash_sha512_update(&state, isk.data(), isk.size());
  Key key;
  crypto_hash_sha512_final(&state, key.data());
  return key;
}

Key confirmationTag(const Key& macKey, const Point& share, View associatedData) {
  ensureSodium();
  const Bytes m = lvCat({share, associatedData});
  crypto_auth_hmacsha512_state state;
  crypto_auth_hmacsha512_init(&state, macKey.data(), macKey.size());
  crypto_auth_hmacsha512_update(&state, m.data(), m.size());
  Key tag;
  crypto_auth_hmacsha512_final(&state, tag.data());
  return tag;
}

bool sameKey(const Key& a, const Key& b) { return sodium_memcmp(a.data(), b.data(), a.size()) == 0; }

}  // namespace sparring::net::cpace
