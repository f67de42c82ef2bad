// The espeak-ng backend: marker placement on word boundaries, phrase structure, determinism
// through the worker process, voices and parameters, and every error path.
#include "host/speech/espeak_synthesizer.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include "host/speech/speech_error.hpp"
#include "test_util.hpp"

namespace coverbal::speech {
namespace {

// "Put the cup <t1/> over there, <c1 chunkborder/> then wave <t2/> twice. <end/>"
SpeechInput knownSentence() {
  SpeechInput in;
  in.text("Put the cup ")
      .marker("t1")
      .text("over there,")
      .marker("c1", true)
      .text(" then wave ")
      .marker("t2");
  in.text("twice.").marker("end");
  return in;
}

SpeechInput withoutMarkers() {
  SpeechInput in;
  in.text("Put the cup over there, then wave twice.");
  return in;
}

const Word& wordAt(const Utterance& u, const std::string& text) {
  auto it =
      std::find_if(u.words.begin(), u.words.end(), [&](const Word& w) { return w.text == text; });
  EXPECT_NE(it, u.words.end()) << text;
  return *it;
}

template <typename F>
void expectSpeechError(F&& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected SpeechError containing '" << needle << "'";
  } catch (const SpeechError& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(EspeakSynthesizer, WordsPhrasesAndMarkersOfAKnownSentence) {
  const Utterance u = synthesize(knownSentence());
  ASSERT_EQ(u.sample_rate_hz, 22050);
  ASSERT_EQ(u.words.size(), 8u);
  const char* expected[] = {"Put", "the", "cup", "over", "there", "then", "wave", "twice"};
  for (std::size_t i = 0; i < 8; ++i) EXPECT_EQ(u.words[i].text, expected[i]);
  ASSERT_EQ(u.phrases.size(), 2u);  // the chunk border (comma) ends an intonation phrase
  EXPECT_EQ(u.phrases[0].word_count, 5u);
  EXPECT_EQ(u.phrases[1].first_word, 5u);
  ASSERT_EQ(u.markers.size(), 4u);
  // A marker takes the start of the next word, or the end of the speech.
  EXPECT_EQ(u.findMarker("t1")->sample, wordAt(u, "over").time.begin_sample);
  EXPECT_EQ(u.findMarker("t2")->sample, wordAt(u, "twice").time.begin_sample);
  EXPECT_EQ(u.findMarker("end")->sample, u.words.back().time.end_sample);
  // A chunk border takes the end of the intonation phrase it closes.
  EXPECT_TRUE(u.findMarker("c1")->chunkborder);
  EXPECT_EQ(u.findMarker("c1")->sample, u.phrases[0].time.end_sample);
  EXPECT_LT(u.phrases[0].time.end_sample, u.phrases[1].time.begin_sample);  // a pause between
  for (const Marker& m : u.markers) EXPECT_DOUBLE_EQ(m.time_ms, m.sample * 1000.0 / 22050.0);
  EXPECT_NO_THROW(validateTimeline(u));
}

// espeak-ng reports no mark event for a mark right after a sentence end (the kitchen study's
// greeting: "Hello there. {t3} In this box ..."); the marker still takes the next word's start,
// a chunk border after a sentence the end of that sentence, and the last one the speech's end.
TEST(EspeakSynthesizer, MarkersAfterASentenceEndTakeTheNextWord) {
  SpeechInput in;
  in.marker("t1").text("Hello there.").marker("t3").text(" In this box are items.");
  in.marker("c2", true).text(" Look at them.").marker("end");
  const Utterance u = synthesize(in);
  ASSERT_EQ(u.markers.size(), 4u);
  EXPECT_EQ(u.findMarker("t1")->sample, wordAt(u, "Hello").time.begin_sample);
  const auto there =
      std::find_if(u.words.begin(), u.words.end(), [](const Word& w) { return w.text == "there"; });
  ASSERT_NE(there, u.words.end());
  ASSERT_NE(there + 1, u.words.end());
  EXPECT_EQ(u.findMarker("t3")->sample, (there + 1)->time.begin_sample) << (there + 1)->text;
  EXPECT_GT(u.findMarker("t3")->sample, there->time.end_sample);  // after the sentence pause
  EXPECT_EQ(u.findMarker("c2")->sample, wordAt(u, "items").time.end_sample);
  EXPECT_EQ(u.findMarker("end")->sample, u.words.back().time.end_sample);
  EXPECT_NO_THROW(validateTimeline(u));
  // The word after the mark keeps its first letter (espeak-ng reports it one character late).
  std::vector<std::string> texts;
  for (const Word& w : u.words) texts.push_back(w.text);
  EXPECT_EQ(texts, (std::vector<std::string>{"Hello", "there", "In", "this", "box", "are", "items",
                                             "Look", "at", "them"}));
}

TEST(EspeakSynthesizer, MarkerTimesFallOnPhonemeEventsAndMarksDoNotShiftTheSpeech) {
  const Utterance marked = synthesize(knownSentence());
  const Utterance plain = synthesize(withoutMarkers());
  // The <mark/> elements change nothing in the audio: same words at the same samples.
  ASSERT_EQ(marked.words.size(), plain.words.size());
  for (std::size_t i = 0; i < plain.words.size(); ++i) {
    EXPECT_EQ(marked.words[i].time.begin_sample, plain.words[i].time.begin_sample)
        << plain.words[i].text;
    EXPECT_EQ(marked.words[i].time.end_sample, plain.words[i].time.end_sample)
        << plain.words[i].text;
  }
  EXPECT_EQ(marked.pcm, plain.pcm);
  // Every marker lies on a phoneme boundary (from espeak's phoneme events) that is also a word
  // boundary of the unmarked synthesis (from its word events).
  for (const Marker& m : marked.markers) {
    const bool on_phoneme =
        std::any_of(marked.phonemes.begin(), marked.phonemes.end(),
                    [&](const Phoneme& p) { return p.time.begin_sample == m.sample; });
    EXPECT_TRUE(on_phoneme) << m.id;
    const bool on_word = std::any_of(plain.words.begin(), plain.words.end(), [&](const Word& w) {
      return w.time.begin_sample == m.sample || w.time.end_sample == m.sample;
    });
    EXPECT_TRUE(on_word) << m.id;
  }
}

TEST(EspeakSynthesizer, SignalEnergyIsLowAtThePauseBoundaryAndHighInTheWords) {
  const Utterance u = synthesize(knownSentence());
  const std::int64_t ms10 = u.sample_rate_hz / 100;
  const std::int64_t border = u.findMarker("c1")->sample;
  const std::int64_t next = u.phrases[1].time.begin_sample;
  const double speech = test::rms(u.pcm, 0, static_cast<std::int64_t>(u.pcm.size()));
  ASSERT_GT(speech, 500.0);
  // Sound right up to the chunk border, silence right after it and right before the next
  // phrase begins.
  EXPECT_GT(test::rms(u.pcm, border - 3 * ms10, border), 0.2 * speech);
  EXPECT_LT(test::rms(u.pcm, border, border + ms10), 0.01 * speech);
  EXPECT_LT(test::rms(u.pcm, next - ms10, next), 0.01 * speech);
  EXPECT_LT(test::rms(u.pcm, border, next), 0.01 * speech);
  // The end marker: nothing audible after the last word.
  const std::int64_t end = u.findMarker("end")->sample;
  EXPECT_LT(test::rms(u.pcm, end, static_cast<std::int64_t>(u.pcm.size())), 0.01 * speech);
}

TEST(EspeakSynthesizer, RepeatedSynthesisInOneProcessIsBitIdentical) {
  // In-process espeak-ng would drift from the second synthesis on; the worker process makes
  // every synthesis a first one.
  const Utterance a = synthesize(knownSentence());
  for (int i = 0; i < 3; ++i) {
    const Utterance b = synthesize(knownSentence());
    ASSERT_EQ(a.pcm.size(), b.pcm.size());
    EXPECT_EQ(a.pcm, b.pcm) << "run " << i;
    ASSERT_EQ(a.phonemes.size(), b.phonemes.size());
    for (std::size_t k = 0; k < a.phonemes.size(); ++k) {
      EXPECT_EQ(a.phonemes[k].name, b.phonemes[k].name);
      EXPECT_EQ(a.phonemes[k].time.begin_sample, b.phonemes[k].time.begin_sample);
    }
    for (std::size_t k = 0; k < a.markers.size(); ++k)
      EXPECT_EQ(a.markers[k].sample, b.markers[k].sample);
  }
}

TEST(EspeakSynthesizer, GermanVoiceRateAndPitch) {
  SpeechInput de;
  de.text("Stell die Tasse ").marker("t1").text("dorthin, ").marker("c1", true).text("dann winke.");
  EspeakVoice v;
  v.name = "de";
  const Utterance u = synthesize(de, v);
  ASSERT_EQ(u.words.size(), 6u);
  EXPECT_EQ(u.words[3].text, "dorthin");
  EXPECT_EQ(u.findMarker("t1")->sample, u.words[3].time.begin_sample);
  EXPECT_EQ(u.phrases.size(), 2u);

  EspeakVoice slow, fast;
  slow.rate_wpm = 120;
  fast.rate_wpm = 320;
  const Utterance us = synthesize(withoutMarkers(), slow);
  const Utterance uf = synthesize(withoutMarkers(), fast);
  EXPECT_GT(us.durationMs(), 1.8 * uf.durationMs());

  EspeakVoice high;
  high.pitch = 90;
  const Utterance base = synthesize(withoutMarkers());
  const Utterance uh = synthesize(withoutMarkers(), high);
  EXPECT_NE(base.pcm, uh.pcm);
  ASSERT_EQ(base.words.size(), uh.words.size());
}

TEST(EspeakSynthesizer, ChunkBorderWithoutPunctuationStillEndsAPhrase) {
  SpeechInput in;
  in.text("take the red cup").marker("c1", true).text("and put it down");
  EXPECT_NE(buildSsml(in).find("cup, <mark"), std::string::npos) << buildSsml(in);
  const Utterance u = synthesize(in);
  ASSERT_EQ(u.phrases.size(), 2u);
  EXPECT_EQ(u.findMarker("c1")->sample, u.phrases[0].time.end_sample);
  EXPECT_EQ(u.phrases[1].first_word, 4u);
}

TEST(EspeakSynthesizer, MarkupCharactersAreSpokenTextNotSsml) {
  SpeechInput in;
  in.text("salt & pepper <mark name=\"x\"/> here");
  EXPECT_EQ(buildSsml(in), "salt &amp; pepper &lt;mark name=\"x\"/&gt; here");
  const Utterance u = synthesize(in);
  EXPECT_TRUE(u.markers.empty());
  EXPECT_GE(u.words.size(), 3u);
}

TEST(EspeakSynthesizer, BadInputIsAClearError) {
  expectSpeechError([] { synthesize(SpeechInput{}); }, "no words");
  expectSpeechError(
      [] {
        SpeechInput in;
        in.text("  ,. ");
        synthesize(in);
      },
      "no words");
  expectSpeechError(
      [] {
        SpeechInput in;
        in.text("bad \xC3\x28 byte");
        synthesize(in);
      },
      "UTF-8");
  expectSpeechError(
      [] {
        SpeechInput in;
        in.text("bell \x07 here");
        synthesize(in);
      },
      "control character");
  expectSpeechError(
      [] {
        SpeechInput in;
        in.text("a").marker("m").text("b").marker("m");
        synthesize(in);
      },
      "duplicate marker id 'm'");
  expectSpeechError(
      [] {
        SpeechInput in;
        in.text("a").marker("");
        synthesize(in);
      },
      "without an id");
  EspeakVoice v;
  v.rate_wpm = 20;
  expectSpeechError([&] { synthesize(withoutMarkers(), v); }, "80..450");
  v = {};
  v.pitch = 101;
  expectSpeechError([&] { synthesize(withoutMarkers(), v); }, "pitch");
}

TEST(EspeakSynthesizer, MissingVoiceAndDataAreClearErrors) {
  EspeakVoice v;
  v.name = "xx-nonexistent";
  expectSpeechError([&] { synthesize(withoutMarkers(), v); }, "voice 'xx-nonexistent' not found");
  EspeakOptions o;
  o.data_dir = "/nonexistent/espeak";
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "holds no espeak-ng data");
  test::TempDir empty;
  o.data_dir = empty.path();
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "holds no espeak-ng data");
}

TEST(EspeakSynthesizer, ZygoteAndFreshProcessGiveIdenticalAudio) {
  EspeakOptions fresh;
  fresh.mode = WorkerMode::kSpawnPerCall;
  const Utterance z = synthesize(knownSentence());
  const Utterance f = synthesize(knownSentence(), {}, fresh);
  EXPECT_EQ(z.pcm, f.pcm);
  ASSERT_EQ(z.markers.size(), f.markers.size());
  for (std::size_t i = 0; i < z.markers.size(); ++i)
    EXPECT_EQ(z.markers[i].sample, f.markers[i].sample);
  // A German synthesis in between leaves no trace in the next English one; German through the
  // zygote equals German from a fresh process too.
  EspeakVoice de;
  de.name = "de";
  SpeechInput satz;
  satz.text("Stell die Tasse dorthin, dann winke.");
  const Utterance zde = synthesize(satz, de);
  EXPECT_EQ(synthesize(knownSentence()).pcm, z.pcm);
  EXPECT_EQ(synthesize(satz, de, fresh).pcm, zde.pcm);
  // Parameters are per request, not per zygote.
  EspeakVoice fast;
  fast.rate_wpm = 300;
  EXPECT_EQ(synthesize(knownSentence(), fast).pcm, synthesize(knownSentence(), fast, fresh).pcm);
}

TEST(EspeakSynthesizer, ZygoteFailuresAreClearErrorsAndNeverHang) {
  test::TempDir dir;
  EspeakOptions o;
  o.worker_path = dir.path() + "/missing-worker";
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "cannot run");

  o.worker_path = dir.write("dies.sh", "#!/bin/sh\nexit 3\n", true);
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "(zygote)");

  o.worker_path = dir.write("hang.sh", "#!/bin/sh\nexec sleep 30\n", true);
  o.timeout_ms = 300;
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "timed out after 300 ms");

  o.timeout_ms = 30000;
  o.worker_path = dir.write("garbage.sh", "#!/bin/sh\necho garbage-garbage\nexec sleep 30\n", true);
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "malformed frame");

  // The real worker still works afterwards (a fresh zygote per worker program).
  EXPECT_EQ(synthesize(withoutMarkers()).words.size(), 8u);
}

TEST(EspeakSynthesizer, WorkerFailuresAreClearErrorsAndNeverHang) {
  test::TempDir dir;
  EspeakOptions o;
  o.mode = WorkerMode::kSpawnPerCall;
  o.worker_path = dir.path() + "/missing-worker";
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "cannot run");

  o.worker_path =
      dir.write("crash.sh", "#!/bin/sh\ncat >/dev/null\necho dying >&2\nkill -SEGV $$\n", true);
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "killed by signal 11");

  o.worker_path = dir.write("hang.sh", "#!/bin/sh\nexec sleep 30\n", true);
  o.timeout_ms = 300;
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "timed out after 300 ms");

  o.timeout_ms = 30000;
  o.worker_path = dir.write("garbage.sh", "#!/bin/sh\ncat >/dev/null\necho garbage\n", true);
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "malformed response");

  o.worker_path = dir.write("nostdin.sh", "#!/bin/sh\nexec 0<&-\nexit 4\n", true);
  expectSpeechError([&] { synthesize(withoutMarkers(), {}, o); }, "exited with code 4");
}

}  // namespace
}  // namespace coverbal::speech
