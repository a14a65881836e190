#pragma once
// ENet set up the way the protocol needs it: CRC32
// on, packet and waiting-data limits sized to our messages, a short peer timeout
// (~1.5 s to notice a silent peer), and no throttling of unreliable packets (the
// throttle drops snapshots as soon as RTT rises, even on loopback).
#include <enet/enet.h>

#include <memory>
#include <string>

#include "net/messages.h"
#include "net/transport.h"

namespace sparring::net {

// enet_initialize once per process, enet_deinitialize at exit.
void ensureEnet();

struct HostDeleter {
  void operator()(ENetHost* h) const { if (h) enet_host_destroy(h); }
};
using HostPtr = std::unique_ptr<ENetHost, HostDeleter>;

// A server on `port` (0: any free port) of `bindAddress` ("" or "0.0.0.0": all), with
// room for `peers` connections, at most `peersPerHost` of them (joined, joining or
// half-open) from one IP address: ENet ignores a CONNECT past that.
// Throws std::runtime_error naming the address if the port cannot be bound.
HostPtr createServerHost(const std::string& bindAddress, uint16_t port, size_t peers, size_t peersPerHost);
HostPtr createClientHost();
uint16_t boundPort(const ENetHost* host);

// "host:port" or "host" (default port); throws std::invalid_argument with the reason.
ENetAddress parseAddress(const std::string& text, uint16_t defaultPort);
std::string addressText(const ENetAddress& a);

void configurePeer(ENetPeer* peer);

// Encodes and queues one message: reliable on the control channel, unreliable on the
// others. Returns false (and frees the packet) if ENet refused it.
bool sendMessage(ENetPeer* peer, Channel channel, const Message& m, const Shape& shape);

// True once the peer has acknowledged every reliable packet queued for it.
bool deliveredAll(const ENetPeer* peer);


}  // namespace sparring::net
