#include "net/join_password.h"

#include <sodium.h>

#include <fstream>
#include <stdexcept>

namespace sparring::net {
namespace {

void ensureSodium() {
  static const bool ready = sodium_init() >= 0;
  if (!ready) throw std::runtime_error("libsodium could not be initialised");
}

// Keyed BLAKE2b over a role label and the parts, each prefixed by its length so that
// no two different part lists hash the same bytes.
Proof keyedProof(const PasswordKey& key, const char* role, std::initializer_list<std::pair<const void*, size_t>> parts) {
  ensureSodium();
  crypto_generichash_state state;
  crypto_generichash_init(&state, key.data(), key.size(), Proof{}.size());
  crypto_generichash_update(&state, reinterpret_cast<const unsigned char*>(role), std::char_traits<char>::length(role) + 1);
  for (const auto& [data, size] : parts) {
    const unsigned char length[2] = {static_cast<unsigned char>(size), static_cast<unsigned char>(size >> 8)};
    crypto_generichash_update(&state, length, sizeof length);
    crypto_generichash_update(&state, static_cast<const unsigned char*>(data), size);
  }
  Proof proof;
  crypto_generichash_final(&state, proof.data(), proof.size());
  return proof;
}

}  // namespace

PasswordKey passwordKey(const std::string& password, const Salt& salt) {
  ensureSodium();
  static_assert(sizeof(Salt) == crypto_pwhash_SALTBYTES);
  PasswordKey key;
  if (crypto_pwhash(key.data(), key.size(), password.data(), password.size(), salt.data(),
                    crypto_pwhash_OPSLIMIT_INTERACTIVE, crypto_pwhash_MEMLIMIT_INTERACTIVE,
                    crypto_pwhash_ALG_ARGON2ID13) != 0)
    throw std::runtime_error("cannot derive the password key: out of memory (Argon2id needs 64 MiB)");
  return key;
}

Proof serverProof(const PasswordKey& key, const Nonce& clientNonce, const Nonce& serverNonce) {
  return keyedProof(key, "sparring-join-v3 server",
                    {{clientNonce.data(), clientNonce.size()}, {serverNonce.data(), serverNonce.size()}});
}

Proof clientProof(const PasswordKey& key, const Nonce& serverNonce, const Nonce& clientNonce, const std::string& name) {
  return keyedProof(key, "sparring-join-v3 client",
                    {{serverNonce.data(), serverNonce.size()}, {clientNonce.data(), clientNonce.size()},
                     {name.data(), name.size()}});
}

bool sameProof(const Proof& a, const Proof& b) { return sodium_memcmp(a.data(), b.data(), a.size()) == 0; }

Nonce randomNonce() {
  ensureSodium();
  Nonce n;
  randombytes_buf(n.data(), n.size());
  return n;
}

Salt randomSalt() {
  ensureSodium();
  Salt s;
  randombytes_buf(s.data(), s.size());
  return s;
}

uint64_t randomToken() {
  ensureSodium();
  uint64_t t = 0;
  while (t == 0) randombytes_buf(&t, sizeof t);
  return t;
}

std::string readPasswordFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the password file " + path);
  std::string line;
  std::getline(in, line);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
  if (line.empty()) throw std::runtime_error("the password file " + path + " has no password on its first line");
  if (line.size() > kMaxPasswordBytes)
    throw std::runtime_error("the password in " + path + " is longer than " + std::to_string(kMaxPasswordBytes) + " bytes");
  return line;
}

}  // namespace sparring::net
