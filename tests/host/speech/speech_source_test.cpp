// Where an utterance's speech comes from (speech_source.hpp): silence for a gesture-only
// utterance, the voice of the text's language, speech made by another TTS (issue 22, items 1, 6
// and 7).
#include "host/speech/speech_source.hpp"

#include <gtest/gtest.h>

#include "host/speech/external_durations.hpp"
#include "host/speech/speech_error.hpp"
#include "host/speech/wav_io.hpp"
#include "tests/host/speech/test_util.hpp"

namespace coverbal::speech {
namespace {

TEST(SpeechSource, AnInputWithoutWordsIsSilenceWithItsMarkers) {
  SpeechInput in;
  in.marker("t1").text("  ,  ").marker("t2", true);
  EXPECT_FALSE(hasWords(in));
  std::string by;
  const Utterance u = speak(in, {}, {}, &by);
  EXPECT_EQ(by, "none (gesture-only utterance)");
  EXPECT_TRUE(u.pcm.empty());
  EXPECT_TRUE(u.words.empty());
  EXPECT_GT(u.sample_rate_hz, 0);
  ASSERT_EQ(u.markers.size(), 2u);
  EXPECT_EQ(u.markers[1].id, "t2");
  EXPECT_TRUE(u.markers[1].chunkborder);
  EXPECT_EQ(u.markers[1].sample, 0);
  // Speech from elsewhere for an utterance without speech is a mistake, said as one.
  SpeechSource ext;
  ext.audio_path = "a.wav";
  ext.durations_path = "a.pho";
  EXPECT_THROW(speak(in, ext), SpeechError);
}

TEST(SpeechSource, TheTextsLanguageChoosesTheVoice) {
  SpeechInput in;
  in.text("Hallo Welt.");
  SpeechSource s;  // default voice "en", not chosen by the user
  EXPECT_EQ(voiceCandidates(in, s), std::vector<std::string>{"en"});
  in.lang = "de-DE";
  EXPECT_EQ(voiceCandidates(in, s), (std::vector<std::string>{"de-DE", "de"}));
  in.lang = "de";
  EXPECT_EQ(voiceCandidates(in, s), std::vector<std::string>{"de"});
  in.lang = "pt_BR";  // an underscore spelling, as some files have it
  EXPECT_EQ(voiceCandidates(in, s), (std::vector<std::string>{"pt-BR", "pt"}));
  // The user's voice speaks its own language's text; another language gets its own voice.
  s.voice.name = "en-us";
  s.voice_given = true;
  in.lang = "en-GB";
  EXPECT_EQ(voiceCandidates(in, s), std::vector<std::string>{"en-us"});
  in.lang = "de-DE";
  EXPECT_EQ(voiceCandidates(in, s), (std::vector<std::string>{"de-DE", "de"}));

  // espeak-ng has "de" but not "de-DE": the primary language speaks, and the summary says so.
  std::string by;
  const Utterance u = speak(in, s, {}, &by);
  EXPECT_EQ(u.words.size(), 2u);
  EXPECT_EQ(by, "espeak-ng de at 175 wpm (xml:lang de-DE)");
  // A language without a voice is an error naming it, not English read aloud.
  in.lang = "xx-YY";
  try {
    speak(in, s);
    ADD_FAILURE() << "xx-YY was spoken";
  } catch (const SpeechError& e) {
    EXPECT_NE(std::string(e.what()).find("xml:lang is 'xx-YY', and espeak-ng has no voice"),
              std::string::npos)
        << e.what();
  }
}

TEST(SpeechSource, SpeechMadeByAnotherTtsIsUsedAsGiven) {
  SpeechInput in;
  in.text("Hello world,").marker("t1").text("wave now.");
  const std::string pho = test::fixture("hello_annotated.pho");
  const DurationsFile d = readDurationsFile(pho);
  test::TempDir dir;
  const std::string wav = dir.path() + "/hello.wav";
  constexpr int kRate = 16000;
  std::vector<std::int16_t> pcm(static_cast<std::size_t>(d.segments.back().end_s * kRate), 0);
  for (std::size_t i = 0; i < pcm.size(); ++i) pcm[i] = static_cast<std::int16_t>(i % 200);
  writeWav(wav, pcm, kRate);
  SpeechSource s;
  s.durations_path = pho;
  s.audio_path = wav;
  std::string by;
  const Utterance u = speak(in, s, {}, &by);
  EXPECT_EQ(by, "external " + wav + " (durations " + pho + ")");
  EXPECT_EQ(u.pcm, pcm);  // the audio as given
  ASSERT_EQ(u.words.size(), 4u);
  const Marker* t1 = u.findMarker("t1");
  ASSERT_NE(t1, nullptr);
  EXPECT_NEAR(t1->time_ms, 900.0, 1e-9);  // "wave" begins after 100 + 300 + 300 + 200 ms
  // Half a pair is an error naming the missing half.
  SpeechSource half;
  half.durations_path = pho;
  try {
    speak(in, half);
    ADD_FAILURE();
  } catch (const SpeechError& e) {
    EXPECT_NE(std::string(e.what()).find("needs --audio FILE.wav"), std::string::npos);
  }
}

TEST(SpeechSource, TheSharedOptionsAreReadAndChecked) {
  SpeechSource s;
  std::vector<std::string> values{"de", "200", "x.pho", "x.wav", "12"};
  std::size_t k = 0;
  const auto value = [&] { return values.at(k++); };
  EXPECT_TRUE(readSpeechOption("--voice", value, s));
  EXPECT_TRUE(readSpeechOption("--rate", value, s));
  EXPECT_TRUE(readSpeechOption("--durations", value, s));
  EXPECT_TRUE(readSpeechOption("--audio", value, s));
  EXPECT_FALSE(readSpeechOption("--out", value, s));
  EXPECT_EQ(s.voice.name, "de");
  EXPECT_TRUE(s.voice_given);
  EXPECT_EQ(s.voice.rate_wpm, 200);
  EXPECT_EQ(s.durations_path, "x.pho");
  EXPECT_EQ(s.audio_path, "x.wav");
  EXPECT_THROW(readSpeechOption("--rate", value, s), std::invalid_argument);  // 12 wpm
}

}  // namespace
}  // namespace coverbal::speech
