#include "controllers/learning/communicator.h"

#include <algorithm>

namespace sparring {

namespace {
class SingleProcess final : public Communicator {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void sum(double*, long) override {}
  void gather(const double* data, long n, double* out) override {
    if (out != data) std::copy(data, data + n, out);
  }
  void broadcast(double*, long) override {}
  void broadcast(std::string&) override {}
};
}  // namespace

Communicator& singleProcess() {
  static SingleProcess one;
  return one;
}

}  // namespace sparring
