// The status query: its datagrams refuse what is not theirs, and a real server on
// loopback answers it (what `sparring-server --status` and the client's LAN list use),
// rate-limits a flood of queries, and keeps serving players meanwhile.
#include <catch2/catch.hpp>
#include <atomic>
#include <random>
#include <thread>

#include "game/net/match_server.h"
#include "net/enet_host.h"
#include "net/status_query.h"
#include "net_test_support.h"

using namespace sparring;

TEST_CASE("status answers decode only for their own query and never outgrow it", "[protocol][status]") {
  net::ServerStatus s;
  s.name = std::string(300, 'n');  // cut to the name limit, not a longer datagram
  s.gameVersion = "0.1.0";
  s.players[0] = std::string(100, 'r');
  s.phase = net::Phase::Running;
  s.round = 2;
  const auto answer = net::encodeStatus(s, 77);
  CHECK(answer.size() <= net::kStatusQueryBytes);
  std::string why;
  auto back = net::decodeStatus(answer, 77, &why);
  REQUIRE(back);
  CHECK(back->name == std::string(net::kMaxNameLength, 'n'));
  CHECK(back->players[0].size() == net::kMaxNameLength);
  CHECK(back->players[1].empty());
  CHECK(back->round == 2);
  CHECK_FALSE(net::decodeStatus(answer, 78, &why));
  CHECK(why == "answers another query");
  for (size_t cut = 0; cut < answer.size(); ++cut)
    CHECK_FALSE(net::decodeStatus(std::span(answer).first(cut), 77));
  std::vector<uint8_t> longer = answer;
  longer.push_back(0);
  CHECK_FALSE(net::decodeStatus(longer, 77, &why));

  const auto query = net::encodeStatusQuery(5);
  CHECK(query.size() == net::kStatusQueryBytes);
  CHECK(net::decodeStatusQuery(query) == 5u);
  CHECK_FALSE(net::decodeStatusQuery(std::span(query).first(query.size() - 1)));  // unpadded: refused
  CHECK(net::looksLikeStatusDatagram(query));
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) {  // random bytes behind the magic: refused, never a crash
    std::vector<uint8_t> junk = answer;
    junk.resize(8 + rng() % 200);
    for (size_t k = 8; k < junk.size(); ++k) junk[k] = static_cast<uint8_t>(rng());
    (void)net::decodeStatus(junk, 77);
  }
}

TEST_CASE("the status limiter answers a burst per address then its rate and bounds its table", "[protocol][status]") {
  net::StatusLimiter limit(2, 50, 4);
  int answered = 0;
  for (int i = 0; i < 20; ++i) answered += limit.allow(1, 0.0);
  CHECK(answered == 4);  // a burst of 2 s worth
  CHECK(limit.allow(1, 0.5));  // one more token after 0.5 s
  CHECK_FALSE(limit.allow(1, 0.5));
  for (uint32_t a = 2; a <= 4; ++a) CHECK(limit.allow(a, 0.5));
  CHECK_FALSE(limit.allow(5, 0.5));  // the table is full of busy addresses
  CHECK(limit.allow(5, 10.0));       // idle ones are forgotten
  CHECK(limit.refused() == 18);
}

TEST_CASE("a server on loopback answers status queries and rate-limits a flood of them", "[net][udp][status]") {
  Content content = loadContent();
  ServerOptions o;
  o.port = 0;
  o.name = "loopback ring";
  MatchServer server(content, o, test::kQuiet);
  std::atomic<bool> stop{false};
  std::thread serving([&] {
    while (!stop) {
      server.update(test::now());
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
  });
  const ENetAddress at = net::parseAddress("127.0.0.1", server.port());
  const auto found = net::queryServers(net::HostPort{"127.0.0.1", server.port()}, 0.5);
  REQUIRE(found.size() == 1);
  CHECK(found[0].status.name == "loopback ring");
  CHECK(found[0].status.gameVersion == gameVersion());
  CHECK(found[0].status.phase == net::Phase::Lobby);
  CHECK(found[0].status.players[0].empty());
  CHECK(found[0].status.maxSpectators == o.maxSpectators);
  CHECK(found[0].address == "127.0.0.1:" + std::to_string(server.port()));
  CHECK(net::statusSummary(found[0].status).find("loopback ring") == 0);

  // A flood from one address: a handful answered, the rest dropped and counted.
  ENetSocket flood = enet_socket_create(ENET_SOCKET_TYPE_DATAGRAM);
  auto query = net::encodeStatusQuery(1);
  for (int i = 0; i < 200; ++i) {
    ENetBuffer b{query.data(), query.size()};
    enet_socket_send(flood, &at, &b, 1);
  }
  enet_socket_destroy(flood);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  stop = true;
  serving.join();
  INFO("refused " << server.statusQueriesRefused());
  CHECK(server.statusQueriesRefused() >= 190);
  CHECK(server.connectionStats().malformed == 0);  // our datagrams never reach ENet as junk
}

TEST_CASE("a flood of new addresses against a full status table buys at most one sweep a second", "[protocol][status]") {
  net::StatusLimiter limit(2, 1e9, 64);
  for (uint32_t a = 1; a <= 64; ++a) REQUIRE(limit.allow(a, 0.0));
  for (uint32_t a = 1; a <= 64; ++a) limit.allow(a, 0.0);  // busy: none can be forgotten
  // Every newcomer used to scan the whole table.
  long answered = 0;
  for (uint32_t a = 1000; a < 21000; ++a) answered += limit.allow(a, 0.5 + (a - 1000) * 1e-4);  // 2 s of newcomers
  CHECK(limit.sweeps() <= 3);
  CHECK(answered <= 3 * 64);  // only what each sweep freed
  CHECK(limit.addresses() <= 64);
}
