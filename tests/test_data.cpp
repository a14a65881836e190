#include "test_files.h"

namespace sparring::test {

std::string testDataPath(const std::string& name) { return std::string(SPARRING_TEST_DATA) + "/" + name; }

}  // namespace sparring::test
