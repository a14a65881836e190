#include "net/client_handshake.h"

namespace sparring::net {

std::string wireName(const std::string& name) {
  std::string out;
  for (size_t i = 0; i < name.size();) {
    const auto lead = static_cast<unsigned char>(name[i]);
    const size_t length = lead < 0x80 ? 1 : lead >> 5 == 0x6 ? 2 : lead >> 4 == 0xe ? 3 : lead >> 3 == 0x1e ? 4 : 1;
    if (i + length > name.size() || out.size() + length > kMaxNameLength) break;
    if (length == 1) out += (lead < 0x20 || lead == 0x7f || lead >= 0x80) ? '?' : name[i];
    else out.append(name, i, length);
    i += length;
  }
  return out;
}

Hello ClientHandshake::start(Hello hello) {
  hello.name = wireName(hello.name);
  hello.clientNonce = randomNonce();
  hello_ = hello;
  return hello_;
}

std::variant<Answer, ClientHandshake::Refusal> ClientHandshake::answer(const Challenge& c) {
  Answer a;
  a.serverNonce = c.serverNonce;
  if (!c.password) return a;
  if (password_.empty()) return Refusal{Reason::WrongPassword, "the server is private: it needs a password"};
  auto it = keys_.find(c.salt);
  if (it == keys_.end()) it = keys_.emplace(c.salt, passwordKey(password_, c.salt)).first;
  const PasswordKey& key = it->second;
  if (!sameProof(c.serverProof, serverProof(key, hello_.clientNonce, c.serverNonce)))
    return Refusal{Reason::WrongPassword,
                   "wrong password: the server could not prove that it knows this one (or it is not the server you meant)"};
  a.proof = clientProof(key, c.serverNonce, hello_.clientNonce, hello_.name);
  return a;
}

}  // namespace sparring::net
