// WAV round trip and live playback's behaviour without a sound device.
#include <gtest/gtest.h>

#include <atomic>

#include "host/speech/live_playback.hpp"
#include "host/speech/speech_error.hpp"
#include "host/speech/wav_io.hpp"
#include "test_util.hpp"

namespace coverbal::speech {
namespace {

TEST(Wav, RoundTripIsExact) {
  test::TempDir dir;
  std::vector<std::int16_t> pcm(22050);
  for (std::size_t i = 0; i < pcm.size(); ++i)
    pcm[i] = static_cast<std::int16_t>((i * 7919) % 65536 - 32768);
  const std::string p = dir.path() + "/x.wav";
  writeWav(p, pcm, 22050);
  const PcmAudio a = readWav(p);
  EXPECT_EQ(a.sample_rate_hz, 22050);
  EXPECT_EQ(a.samples, pcm);
}

TEST(Wav, ErrorsNameTheFile) {
  EXPECT_THROW(writeWav("/nonexistent-dir/x.wav", {1, 2, 3}, 22050), SpeechError);
  EXPECT_THROW(writeWav("/tmp/x.wav", {1}, 0), SpeechError);
  try {
    readWav("/nonexistent-dir/x.wav");
    ADD_FAILURE();
  } catch (const SpeechError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-dir/x.wav"), std::string::npos);
  }
  test::TempDir dir;
  const std::string txt = dir.write("not.wav", "this is not audio");
  EXPECT_THROW(readWav(txt), SpeechError);
}

TEST(LivePlayback, NoDeviceIsReportedAndNothingBlocks) {
  // A card that exists on no machine: the no-device path, whatever this machine has.
  const std::vector<std::int16_t> pcm(2205, 100);
  const PlaybackResult r =
      play(pcm, 22050, realtimeNowNs() + 60'000'000'000LL, {"hw:97,0", 100, 20'000'000});
  EXPECT_EQ(r.status, PlaybackResult::Status::kNoDevice);
  EXPECT_NE(r.message.find("no sound device"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("hw:97,0"), std::string::npos) << r.message;
  EXPECT_FALSE(probePlaybackDevice("hw:97,0").empty());
}

TEST(LivePlayback, DefaultDeviceAgreesWithTheProbe) {
  // On this build machine there is no sound device: play() must say so and return. Where a
  // device exists, the probe says so and we do not make noise in a unit test.
  const std::string why = probePlaybackDevice("default");
  if (!why.empty()) {
    const PlaybackResult r = play(std::vector<std::int16_t>(100, 0), 22050, realtimeNowNs());
    EXPECT_EQ(r.status, PlaybackResult::Status::kNoDevice);
    EXPECT_NE(r.message.find("no sound device"), std::string::npos) << r.message;
  }
}

TEST(LivePlayback, StartAlignmentOnTheNullDevice) {
  // ALSA's "null" PCM accepts and discards audio: exercises the timed-start path end to end.
  if (!probePlaybackDevice("null").empty()) GTEST_SKIP() << "no ALSA null PCM configured";
  const std::vector<std::int16_t> pcm(2205, 100);
  const PlaybackResult r =
      play(pcm, 22050, realtimeNowNs() + 150'000'000, {"null", 50, 20'000'000});
  EXPECT_EQ(r.status, PlaybackResult::Status::kPlayed) << r.message;
  // Aligned by silence padding at sample resolution.
  EXPECT_LE(std::abs(r.start_error_ns), 1'000'000'000 / 22050 + 1);
  const PlaybackResult late =
      play(pcm, 22050, realtimeNowNs() - 1'000'000'000, {"null", 50, 20'000'000});
  EXPECT_EQ(late.status, PlaybackResult::Status::kLate) << late.message;
}

TEST(LivePlayback, StopEndsPlaybackAndDropsTheRest) {
  if (!probePlaybackDevice("null").empty()) GTEST_SKIP() << "no ALSA null PCM configured";
  const std::vector<std::int16_t> pcm(22050 * 20, 100);  // 20 s
  std::atomic<bool> stop{true};
  PlaybackOptions o{"null", 50, 10'000'000'000};  // late: never, on a loaded machine
  o.stop = &stop;
  // Stopped while waiting for a start a minute away: nothing was written.
  const PlaybackResult before = play(pcm, 22050, realtimeNowNs() + 60'000'000'000LL, o);
  EXPECT_EQ(before.status, PlaybackResult::Status::kStopped) << before.message;
  EXPECT_EQ(before.samples_written, 0u);
  // Stopped once the start is due (its wait is over): the write loop drops everything. (The
  // null PCM consumes faster than real time, so a stop half-way cannot be placed reliably.)
  const PlaybackResult due = play(pcm, 22050, realtimeNowNs(), o);
  EXPECT_EQ(due.status, PlaybackResult::Status::kStopped) << due.message;
  EXPECT_EQ(due.samples_written, 0u);
  // Not stopped: everything is written.
  stop = false;
  const PlaybackResult all =
      play(std::vector<std::int16_t>(2205, 100), 22050, realtimeNowNs() + 100'000'000, o);
  EXPECT_EQ(all.status, PlaybackResult::Status::kPlayed) << all.message;
  EXPECT_EQ(all.samples_written, 2205u);
}

}  // namespace
}  // namespace coverbal::speech
