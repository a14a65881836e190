#pragma once
// CPace, the balanced PAKE of the CFRG draft (draft-irtf-cfrg-cpace), with the cipher
// suite CPACE-RISTR255-SHA512 and its initiator-responder transcript; built on
// libsodium's ristretto255 and SHA-512. Pinned by the draft's test vectors
// (tests/cpace_test.cpp). join_password.h puts it to work for a join.
//
// Both parties derive a secret generator from the password-related string (PRS), the
// channel identifier (CI) and the session id (sid), send one share each, and get the
// same intermediate session key (ISK) only if every input matched. A share reveals
// nothing to test password guesses against: an active attacker gets one guess a run.
#include <array>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

namespace sparring::net::cpace {

using Bytes = std::vector<uint8_t>;
using View = std::span<const uint8_t>;
using Point = std::array<uint8_t, 32>;   // a ristretto255 element's encoding
using Scalar = std::array<uint8_t, 32>;  // little endian
using Key = std::array<uint8_t, 64>;     // SHA-512 sized: ISK, the MAC key, a MAC tag

constexpr const char* kDsi = "CPaceRistretto255";

// libsodium ready for use (once a process); throws std::runtime_error if it cannot be.
void ensureSodium();
// A string's bytes, for the functions below.
inline View bytesOf(std::string_view s) { return {reinterpret_cast<const uint8_t*>(s.data()), s.size()}; }

// The draft's string utilities: LEB128 length before the bytes, and that for each part.
Bytes prependLen(View data);
Bytes lvCat(std::initializer_list<View> parts);
// lv_cat(DSI, PRS, zero padding that fills SHA-512's first 128-byte block, CI, sid).
Bytes generatorString(View dsi, View prs, View ci, View sid);

// The secret generator: ristretto255's element derivation of SHA-512(generator string).
Point calculateGenerator(View prs, View ci, View sid);
// 32 random bytes with the bits above the group's 252 cleared.
Scalar sampleScalar();
// encode(y * g) for a generator this side derived; nullopt only for a zero scalar.
std::optional<Point> scalarMult(const Scalar& y, const Point& g);
// encode(y * decode(X)), or nullopt for what the draft maps to the neutral element: an X
// that does not decode, or a product that is the identity. The party must then abort.
std::optional<Point> scalarMultVfy(const Scalar& y, const Point& X);

// ISK = SHA-512(lv_cat(DSI || "_ISK", sid, K) || lv_cat(Ya, ADa) || lv_cat(Yb, ADb)).
Key intermediateKey(View sid, const Point& K, const Point& Ya, View ADa, const Point& Yb, View ADb);

// Key confirmation as the draft suggests: mac_key = SHA-512("CPaceMac" || sid || ISK), and
// each party's tag HMAC-SHA-512(mac_key, lv_cat(its share, its associated data)).
Key macKey(View sid, const Key& isk);
Key confirmationTag(const Key& macKey, const Point& share, View associatedData);
bool sameKey(const Key& a, const Key& b);  // constant time

}  // namespace sparring::net::cpace
