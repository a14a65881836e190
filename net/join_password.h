#pragma once
// Private matches: joining needs the server's password, proven by a keyed BLAKE2b hash
// (libsodium) over a nonce the server draws for each connection. The password never
// crosses the wire, and an answer recorded from one connection fails on the next.
// A recorded exchange still lets an eavesdropper test guesses offline: a password
// should be long and random (README, "Hosting").
#include <array>
#include <cstdint>
#include <string>

namespace sparring::net {

using PasswordKey = std::array<uint8_t, 32>;
using PasswordProof = std::array<uint8_t, 32>;

PasswordKey passwordKey(const std::string& password);
PasswordProof passwordProof(const PasswordKey& key, uint64_t serverNonce, const std::string& name);
// Constant-time comparison against the proof this key gives.
bool proofMatches(const PasswordKey& key, uint64_t serverNonce, const std::string& name, const PasswordProof& proof);
// A fresh unpredictable nonce (the system's random source).
uint64_t randomNonce();

// The password in a file's first line (trailing spaces and the newline dropped).
// Throws std::runtime_error naming the file if it cannot be read or the line is empty.
std::string readPasswordFile(const std::string& path);

}  // namespace sparring::net
