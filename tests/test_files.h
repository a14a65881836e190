#pragma once
// A temporary folder of the test's own, removed afterwards: tests of two checkouts
// running at once never write each other's files.
#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

namespace sparring::test {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "sparring-test-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder");
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// A file of tests/data in the source tree (test_data.cpp alone knows where that is).
std::string testDataPath(const std::string& name);

}  // namespace sparring::test
