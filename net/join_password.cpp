#include "net/join_password.h"

#include <sodium.h>

#include <fstream>
#include <stdexcept>

#include "net/cpace.h"

namespace sparring::net {
namespace {

constexpr const char* kChannel = "sparring join";  // CI, with the protocol version
constexpr const char* kServerRole = "sparring server";  // ADa

std::string channelIdentifier() { return std::string(kChannel) + " " + std::to_string(kProtocolVersion); }

using cpace::bytesOf;
using cpace::ensureSodium;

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

JoinSecret JoinSecret::derive(const std::string& password) {
  JoinSecret s;
  s.salt = randomSalt();
  s.key = passwordKey(password, s.salt);
  return s;
}

JoinPake::JoinPake(Side side, const PasswordKey& key, const Nonce& clientNonce, const Nonce& serverNonce,
                   const std::string& clientName)
    : side_(side),
      ownData_(side == Side::Server ? kServerRole : clientName),
      theirData_(side == Side::Server ? clientName : kServerRole) {
  std::copy(clientNonce.begin(), clientNonce.end(), sid_.begin());
  std::copy(serverNonce.begin(), serverNonce.end(), sid_.begin() + clientNonce.size());
  const cpace::Point generator = cpace::calculateGenerator(key, bytesOf(channelIdentifier()), sid_);
  scalar_ = cpace::sampleScalar();
  share_ = *cpace::scalarMult(scalar_, generator);  // a non-zero scalar times a generator is never the identity
}

JoinPake::~JoinPake() {
  sodium_memzero(scalar_.data(), scalar_.size());
  sodium_memzero(macKey_.data(), macKey_.size());
}

bool JoinPake::receive(const Share& theirs) {
  received_ = false;
  const auto K = cpace::scalarMultVfy(scalar_, theirs);
  if (!K) return false;
  theirs_ = theirs;
  const Share& Ya = side_ == Side::Server ? share_ : theirs_;
  const Share& Yb = side_ == Side::Server ? theirs_ : share_;
  const std::string& ADa = side_ == Side::Server ? ownData_ : theirData_;
  const std::string& ADb = side_ == Side::Server ? theirData_ : ownData_;
  cpace::Key isk = cpace::intermediateKey(sid_, *K, Ya, bytesOf(ADa), Yb, bytesOf(ADb));
  macKey_ = cpace::macKey(sid_, isk);
  sodium_memzero(isk.data(), isk.size());
  received_ = true;
  return true;
}

Tag JoinPake::tag() const {
  if (!received_) return Tag{};
  return cpace::confirmationTag(macKey_, share_, bytesOf(ownData_));
}

bool JoinPake::confirms(const Tag& theirs) const {
  if (!received_) return false;
  return cpace::sameKey(theirs, cpace::confirmationTag(macKey_, theirs_, bytesOf(theirData_)));
}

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

void forgetPassword(std::string& password) {
  if (!password.empty()) sodium_memzero(password.data(), password.size());
  password.clear();
  password.shrink_to_fit();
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
