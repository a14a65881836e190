#include "net/enet_host.h"

#include <algorithm>
#include <cstdlib>
#include <mutex>
#include <stdexcept>

namespace sparring::net {

void ensureEnet() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (enet_initialize() != 0) throw std::runtime_error("ENet could not be initialized");
    std::atexit(enet_deinitialize);
  });
}

namespace {
void limit(ENetHost* host) {
  host->checksum = enet_crc32;
  host->maximumPacketSize = kMaxPacketBytes;
  host->maximumWaitingData = 64 * 1024;  // a few seconds of our traffic; ENet's default is 32 MB
}
}  // namespace

HostPtr createServerHost(const std::string& bindAddress, uint16_t port, size_t peers, size_t peersPerHost) {
  ensureEnet();
  ENetAddress address;
  address.host = ENET_HOST_ANY;
  address.port = port;
  if (!bindAddress.empty() && bindAddress != "0.0.0.0" && enet_address_set_host(&address, bindAddress.c_str()) != 0)
    throw std::runtime_error("cannot resolve bind address '" + bindAddress + "'");
  HostPtr host(enet_host_create(&address, peers, kChannelCount, 0, 0));
  if (!host)
    throw std::runtime_error("cannot listen on UDP " + (bindAddress.empty() ? std::string("*") : bindAddress) + ":" +
                             std::to_string(port) + " (port in use or not permitted?)");
  limit(host.get());
  // Half-open connects count too: without this one host's CONNECT flood takes every slot.
  host->duplicatePeers = std::max<size_t>(1, peersPerHost);
  return host;
}

HostPtr createClientHost() {
  ensureEnet();
  HostPtr host(enet_host_create(nullptr, 1, kChannelCount, 0, 0));
  if (!host) throw std::runtime_error("cannot create a UDP socket for the client");
  limit(host.get());
  return host;
}

uint16_t boundPort(const ENetHost* host) {
  ENetAddress a;
  if (enet_socket_get_address(host->socket, &a) != 0) return host->address.port;
  return a.port;
}

ENetAddress parseAddress(const std::string& text, uint16_t defaultPort) {
  ensureEnet();
  std::string name = text;
  uint16_t port = defaultPort;
  const auto colon = text.rfind(':');
  if (colon != std::string::npos) {
    name = text.substr(0, colon);
    const std::string p = text.substr(colon + 1);
    char* end = nullptr;
    const long v = std::strtol(p.c_str(), &end, 10);
    if (p.empty() || *end != '\0' || v < 1 || v > 65535)
      throw std::invalid_argument("bad port '" + p + "' in '" + text + "' (expected 1-65535)");
    port = static_cast<uint16_t>(v);
  }
  if (name.empty()) throw std::invalid_argument("no host name in '" + text + "'");
  ENetAddress a;
  if (enet_address_set_host(&a, name.c_str()) != 0) throw std::invalid_argument("cannot resolve host '" + name + "'");
  a.port = port;
  return a;
}

std::string addressText(const ENetAddress& a) {
  char ip[64] = "?";
  enet_address_get_host_ip(&a, ip, sizeof ip);
  return std::string(ip) + ":" + std::to_string(a.port);
}

void configurePeer(ENetPeer* peer) {
  // A silent peer is noticed within ~4-12 s. Tighter limits (8, 1000, 3000) notice it
  // in ~1.5 s but drop healthy peers on a link losing a quarter of its packets, because
  // ENet retransmits with exponential backoff; a silent player costs nothing meanwhile
  // (its actions are held). ENet pings only when nothing has arrived for the ping
  // interval; at 1 s even a link losing a quarter of its packets never goes that long
  // without a snapshot or an input, so a match sends no pings (each reliable packet is
  // a chance, on such a link, to exhaust ENet's retransmissions).
  enet_peer_timeout(peer, 32, 4000, 12000);
  enet_peer_ping_interval(peer, 1000);
  // Acceleration and deceleration 0: the throttle stays at its initial, open value.
  enet_peer_throttle_configure(peer, 5000, 0, 0);
  peer->packetThrottle = ENET_PEER_PACKET_THROTTLE_SCALE;
}

bool sendMessage(ENetPeer* peer, Channel channel, const Message& m, const Shape& shape) {
  const std::vector<uint8_t> bytes = encode(m, shape);
  const enet_uint32 flags = channel == kControlChannel ? ENET_PACKET_FLAG_RELIABLE : 0;
  ENetPacket* packet = enet_packet_create(bytes.data(), bytes.size(), flags);
  if (!packet) return false;
  if (enet_peer_send(peer, channel, packet) != 0) {
    enet_packet_destroy(packet);  // on failure the caller still owns it
    return false;
  }
  return true;
}

bool deliveredAll(const ENetPeer* peer) {
  return peer->reliableDataInTransit == 0 && enet_list_empty(&peer->outgoingCommands) &&
         enet_list_empty(&peer->sentReliableCommands);
}

}  // namespace sparring::net
