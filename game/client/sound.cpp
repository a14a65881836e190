#include "game/client/sound.h"

#include <AL/al.h>
#include <AL/alc.h>

#include <algorithm>
#include <vector>

#include "game/client/sound_synth.h"

namespace sparring::client {
namespace {

constexpr int kRate = 44100;

ALuint upload(const std::vector<int16_t>& pcm) {
  ALuint b = 0;
  alGenBuffers(1, &b);
  alBufferData(b, AL_FORMAT_MONO16, pcm.data(), static_cast<ALsizei>(pcm.size() * sizeof(int16_t)), kRate);
  return b;
}

}  // namespace

Sound::Sound(bool muted) : muted_(muted) {
  if (!muted_) open();
}

void Sound::setMuted(bool muted) {
  muted_ = muted;
  if (!muted_) open();
}

void Sound::open() {
  if (tried_) return;
  tried_ = true;
  ALCdevice* device = alcOpenDevice(nullptr);
  if (!device) {
    problem_ = "no audio device: the game is silent";
    return;
  }
  ALCcontext* context = alcCreateContext(device, nullptr);
  if (!context || !alcMakeContextCurrent(context)) {
    if (context) alcDestroyContext(context);
    alcCloseDevice(device);
    problem_ = "the audio device would not open: the game is silent";
    return;
  }
  device_ = device, context_ = context;
  for (int k = 0; k < kThumps; ++k) thumps_[k] = upload(punchThump((k + 0.5) / kThumps, kRate, k + 1));
  bell_ = upload(roundBell(kRate));
  alGenSources(kSources, sources_);
  if (alGetError() != AL_NO_ERROR) problem_ = "OpenAL refused the sounds";
}

Sound::~Sound() {
  if (!context_) return;
  alDeleteSources(kSources, sources_);
  alDeleteBuffers(kThumps, thumps_);
  alDeleteBuffers(1, &bell_);
  alcMakeContextCurrent(nullptr);
  alcDestroyContext(static_cast<ALCcontext*>(context_));
  alcCloseDevice(static_cast<ALCdevice*>(device_));
}

void Sound::play(unsigned buffer, float gain) {
  if (!context_ || muted_) return;
  const ALuint s = sources_[next_];
  next_ = (next_ + 1) % kSources;
  alSourceStop(s);
  alSourcei(s, AL_BUFFER, static_cast<ALint>(buffer));
  alSourcef(s, AL_GAIN, gain);
  alSourcePlay(s);
}

void Sound::punch(double strength) {
  strength = std::clamp(strength, 0.0, 1.0);
  play(thumps_[std::min(kThumps - 1, static_cast<int>(strength * kThumps))], float(0.5 + 0.5 * strength));
}

void Sound::bell() { play(bell_, 0.8f); }

}  // namespace sparring::client
