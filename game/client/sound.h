#pragma once
// Sound through OpenAL: the punch thumps and the round bell (sound_synth.h), played
// on a small pool of sources. The device opens when sound is first wanted (not at all
// under --mute until M unmutes); without one the client stays silent and says so once.
#include <string>

namespace sparring::client {

class Sound {
 public:
  explicit Sound(bool muted);
  ~Sound();
  Sound(const Sound&) = delete;
  Sound& operator=(const Sound&) = delete;

  bool available() const { return context_ != nullptr; }
  // Why there is no sound (empty while there is, or while it was never wanted).
  const std::string& problem() const { return problem_; }
  bool muted() const { return muted_; }
  void setMuted(bool muted);
  // strength in [0, 1]: picks a thump and its loudness.
  void punch(double strength);
  void bell();

 private:
  void play(unsigned buffer, float gain);
  void open();
  bool tried_ = false;
  static constexpr int kThumps = 3, kSources = 8;
  void* device_ = nullptr;
  void* context_ = nullptr;
  unsigned thumps_[kThumps] = {}, bell_ = 0, sources_[kSources] = {};
  int next_ = 0;
  bool muted_;
  std::string problem_;
};

}  // namespace sparring::client
