#pragma once
// Shared by the fuzz targets. Each target defines LLVMFuzzerTestOneInput; built with
// -DSPARRING_FUZZ=ON (clang) it is a libFuzzer binary, otherwise replay_corpus.cpp gives
// it a main() that runs every file of its seed corpus once (CTest does, in every build).
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "engine/scene_def.h"
#include "engine/world.h"
#include "game/match_core.h"
#include "net/messages.h"

namespace sparring::fuzz {

// Inputs the parser under test took as valid (a decoded message, a loaded file, a peer
// that joined). The corpus replay checks it per file: a seed named seed-* must be
// taken and one named bad-* refused, so that a format change that leaves the seeds
// behind fails CTest instead of fuzzing nothing but the error paths.
inline long& acceptedInputs() {
  static long n = 0;
  return n;
}
inline void accepted() { ++acceptedInputs(); }

inline const net::Shape& ringShape() {
  static const net::Shape shape = [] {
    World world(loadScene(assetPath("scenes/ring.json")));
    return MatchCore::shapeOf(world);
  }();
  return shape;
}

// The bytes as a file that loaders given a path can read (an anonymous memory file).
class MemoryFile {
 public:
  MemoryFile(const uint8_t* data, size_t size) : fd_(memfd_create("fuzz-input", MFD_CLOEXEC)) {
    if (fd_ < 0) std::abort();
    for (size_t done = 0; done < size;) {
      const ssize_t n = ::write(fd_, data + done, size - done);
      if (n <= 0) std::abort();
      done += static_cast<size_t>(n);
    }
  }
  ~MemoryFile() { ::close(fd_); }
  std::string path() const { return "/proc/self/fd/" + std::to_string(fd_); }

 private:
  int fd_;
};

}  // namespace sparring::fuzz
