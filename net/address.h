#pragma once
// Addresses as text, for code that must not see ENet: "host[:port]".
#include <cstdint>
#include <string>

namespace sparring::net {

constexpr uint16_t kDefaultPort = 27960;
constexpr const char* kBroadcastHost = "255.255.255.255";  // every host of the local network

// The host part of "host:port" (the whole text when it has no port): what bans and
// per-address limits are keyed by, whatever port a peer connects from.
inline std::string addressHost(const std::string& address) {
  const size_t colon = address.rfind(':');
  return colon == std::string::npos ? address : address.substr(0, colon);
}

// "host[:port]" split, the port checked (1-65535) or the default; throws
// std::invalid_argument saying what is wrong. The host is resolved only on use.
struct HostPort {
  std::string host;
  uint16_t port = kDefaultPort;
  std::string text() const { return host + ":" + std::to_string(port); }
};
HostPort parseHostPort(const std::string& text, uint16_t defaultPort = kDefaultPort);

}  // namespace sparring::net
