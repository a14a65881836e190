#pragma once
// Private matches: a password both sides prove to each other without sending it.
//
// The key is Argon2id (libsodium's interactive limits: slow and memory-hard) of the
// password with the server's salt, drawn afresh each time the server starts and sent in
// the Challenge; so a recorded exchange costs an attacker one Argon2id per guess, and
// only against this server's run. The server proves first, over both nonces, that it
// holds the key; the client answers only a server that did, over both nonces and the
// name it sent. A rogue server (anyone answering on the LAN) thus learns nothing to
// test guesses against, and no proof from one connection passes on another.
#include <array>
#include <cstdint>
#include <string>

#include "net/messages.h"

namespace sparring::net {

using PasswordKey = std::array<uint8_t, 32>;

// Throws std::runtime_error if libsodium cannot allocate Argon2id's memory.
PasswordKey passwordKey(const std::string& password, const Salt& salt);
Proof serverProof(const PasswordKey& key, const Nonce& clientNonce, const Nonce& serverNonce);
Proof clientProof(const PasswordKey& key, const Nonce& serverNonce, const Nonce& clientNonce, const std::string& name);
// Constant-time comparison.
bool sameProof(const Proof& a, const Proof& b);

// Unpredictable values from the system's random source.
Nonce randomNonce();
Salt randomSalt();
uint64_t randomToken();  // never 0

constexpr size_t kMaxPasswordBytes = 1023;

// The password in a file's first line (trailing spaces and the newline dropped).
// Throws std::runtime_error naming the file if it cannot be read, the line is empty or
// longer than kMaxPasswordBytes (never cut: a cut password would fail without a word).
std::string readPasswordFile(const std::string& path);

}  // namespace sparring::net
