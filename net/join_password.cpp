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

constexpr char kContext[] = "sparring-join-v1";

}  // namespace

PasswordKey passwordKey(const std::string& password) {
  ensureSodium();
  PasswordKey key;
  crypto_generichash(key.data(), key.size(), reinterpret_cast<const unsigned char*>(password.data()), password.size(),
                     reinterpret_cast<const unsigned char*>(kContext), sizeof kContext - 1);
  return key;
}

PasswordProof passwordProof(const PasswordKey& key, uint64_t serverNonce, const std::string& name) {
  ensureSodium();
  crypto_generichash_state state;
  crypto_generichash_init(&state, key.data(), key.size(), 32);
  uint8_t nonce[8];
  for (int i = 0; i < 8; ++i) nonce[i] = static_cast<uint8_t>(serverNonce >> (8 * i));
  crypto_generichash_update(&state, nonce, sizeof nonce);
  crypto_generichash_update(&state, reinterpret_cast<const unsigned char*>(name.data()), name.size());
  PasswordProof proof;
  crypto_generichash_final(&state, proof.data(), proof.size());
  return proof;
}

bool proofMatches(const PasswordKey& key, uint64_t serverNonce, const std::string& name, const PasswordProof& proof) {
  const PasswordProof expected = passwordProof(key, serverNonce, name);
  return sodium_memcmp(expected.data(), proof.data(), proof.size()) == 0;
}

uint64_t randomNonce() {
  ensureSodium();
  uint64_t n;
  randombytes_buf(&n, sizeof n);
  return n;
}

std::string readPasswordFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read the password file " + path);
  std::string line;
  std::getline(in, line);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.pop_back();
  if (line.empty()) throw std::runtime_error("the password file " + path + " has no password on its first line");
  return line;
}

}  // namespace sparring::net
