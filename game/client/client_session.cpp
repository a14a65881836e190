#include "game/client/client_session.h"

namespace sparring::client {

void CommandInbox::set(const BoxerCommand& c) {
  std::lock_guard lock(mutex_);
  const bool changed = c.type != latest_.type || c.hand != latest_.hand || c.targetBone != latest_.targetBone ||
                       (c.point - latest_.point).norm() > 1e-9;
  latest_ = c;
  if (changed) received_.push_back(c);
}

BoxerCommand CommandInbox::latest() const {
  std::lock_guard lock(mutex_);
  return latest_;
}

std::vector<BoxerCommand> CommandInbox::received() const {
  std::lock_guard lock(mutex_);
  return received_;
}

}  // namespace sparring::client
