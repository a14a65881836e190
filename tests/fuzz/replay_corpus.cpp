// main() for a fuzz target outside libFuzzer: runs each file (or each file of each
// folder) given once, so that CTest replays the seed corpus in every build. A file named
// seed-* must be accepted by the target (fuzz_support.h), one named bad-* refused; the
// others (what libFuzzer grew) only must not crash.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

int main(int argc, char** argv) {
  long files = 0, taken = 0, wrong = 0;
  auto run = [&](const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const long before = sparring::fuzz::acceptedInputs();
    LLVMFuzzerTestOneInput(bytes.data(), bytes.size());
    const bool accepted = sparring::fuzz::acceptedInputs() > before;
    const std::string name = p.filename().string();
    if (name.rfind("seed-", 0) == 0 && !accepted) {
      std::fprintf(stderr, "%s: a seed the target no longer accepts (regrow the corpus: docs/hosting.md)\n", p.c_str());
      ++wrong;
    }
    if (name.rfind("bad-", 0) == 0 && accepted) {
      std::fprintf(stderr, "%s: a bad input the target now accepts\n", p.c_str());
      ++wrong;
    }
    taken += accepted;
    ++files;
  };
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path p(argv[i]);
    if (std::filesystem::is_directory(p)) {
      for (const auto& e : std::filesystem::directory_iterator(p))
        if (e.is_regular_file()) run(e.path());
    } else if (std::filesystem::is_regular_file(p)) {
      run(p);
    } else {
      std::fprintf(stderr, "%s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  std::printf("%ld inputs ran, %ld accepted\n", files, taken);
  return files > 0 && taken > 0 && wrong == 0 ? 0 : 1;
}
