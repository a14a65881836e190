#include "net/host_log_limiter.h"

#include <algorithm>
#include <cmath>

namespace sparring::net {
namespace {
constexpr size_t kMaxHosts = 4096;  // hosts remembered; those with nothing held and a full bucket go first
}

HostLogLimiter::HostLogLimiter(LogLine log, int burst, double seconds)
    : log_(std::move(log)), burst_(std::max(1, burst)), seconds_(seconds) {}

void HostLogLimiter::line(const std::string& host, const std::string& text, double now) {
  const double rate = 1 / seconds_;
  if (hosts_.size() >= kMaxHosts)
    std::erase_if(hosts_, [&](const auto& kv) { return kv.second.held == 0 && kv.second.tokens + (now - kv.second.at) * rate >= burst_; });
  auto [it, fresh] = hosts_.try_emplace(host, Host{burst_, now, 0, 0, {}});
  Host& h = it->second;
  h.tokens = std::min(burst_, h.tokens + (now - h.at) * rate);
  h.at = now;
  if (h.tokens < 1) {
    if (h.held++ == 0) h.heldSince = now;
    h.last = text;
    ++heldBack_;
    return;
  }
  h.tokens -= 1;
  if (h.held) summarize(host, h, now);
  log_(text);
}

void HostLogLimiter::sweep(double now) {
  for (auto& [host, h] : hosts_)
    if (h.held && now - h.heldSince >= seconds_) summarize(host, h, now);
}

void HostLogLimiter::summarize(const std::string& host, Host& h, double now) {
  log_(std::to_string(h.held) + " more line(s) about " + host + " held back over " +
       std::to_string(static_cast<long>(std::ceil(now - h.heldSince))) + " s; the last: " + h.last);
  h.held = 0;
  h.last.clear();
}

}  // namespace sparring::net
