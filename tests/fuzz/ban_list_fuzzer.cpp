// The server's ban list: a bad line is a runtime_error naming it, nothing else.
#include <stdexcept>
#include <string_view>

#include "fuzz_support.h"
#include "net/ban_list.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const auto list = sparring::net::BanList::parse(std::string_view(reinterpret_cast<const char*>(data), size), "bans.txt");
    list.contains("127.0.0.1:5");
    sparring::fuzz::accepted();
  } catch (const std::runtime_error&) {
  }
  return 0;
}
