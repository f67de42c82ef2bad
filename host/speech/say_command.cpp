// `coverbal say`: synthesise a sentence with espeak-ng, print its timeline, write a WAV and/or
// play it. Markers can be written inline as {id} or {id|} (chunk border), e.g.
//   coverbal say "Put the cup {t1} over there, {c1|} then wave." --out x.wav
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "host/speech/espeak_synthesizer.hpp"
#include "host/speech/speech_source.hpp"
#include "host/speech/live_playback.hpp"
#include "host/speech/speech_error.hpp"
#include "host/speech/wav_io.hpp"

namespace coverbal::cli {

namespace {
speech::SpeechInput parseInline(const std::string& s) {
  speech::SpeechInput in;
  std::string text;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '{') {
      text.push_back(s[i]);
      continue;
    }
    const auto close = s.find('}', i);
    if (close == std::string::npos)
      throw speech::SpeechError("unclosed '{' at character " + std::to_string(i + 1));
    std::string id = s.substr(i + 1, close - i - 1);
    bool border = false;
    if (!id.empty() && id.back() == '|') {
      border = true;
      id.pop_back();
    }
    if (!text.empty()) in.text(text);
    text.clear();
    in.marker(id, border);
    i = close;
  }
  if (!text.empty()) in.text(text);
  return in;
}

void usage() {
  std::printf(
      "usage: coverbal say TEXT [--voice NAME] [--rate WPM] [--pitch 0..100] [--range 0..100]\n"
      "                         [--lang TAG] [--data DIR] [--out FILE.wav] [--play] [--phonemes]\n"
      "       coverbal say TEXT --durations FILE --audio FILE.wav [--out FILE.wav] [--play]\n"
      "Synthesises TEXT with espeak-ng and prints words, phrases and markers (ms from the first\n"
      "sample). Markers inline: {id}, chunk border {id|}. --play plays live through ALSA (if\n"
      "the machine has a sound device; otherwise it says so and carries on). --lang: the\n"
      "text's language (as xml:lang: its voice speaks it). With --durations and --audio the\n"
      "timeline is that of speech made by another TTS (MaryTTS REALISED_DURATIONS or an\n"
      "MBROLA .pho), aligned to TEXT's words as perform and plan align it.\n");
}
}  // namespace

int runSay(const std::vector<std::string>& args) {
  std::string text, out;
  bool play = false, phonemes = false;
  speech::SpeechSource source;
  speech::EspeakVoice& voice = source.voice;
  speech::EspeakOptions options;
  std::string lang;
  try {
    for (std::size_t i = 0; i < args.size(); ++i) {
      const std::string& a = args[i];
      auto value = [&]() -> const std::string& {
        if (i + 1 >= args.size()) throw std::invalid_argument("option " + a + " needs a value");
        return args[++i];
      };
      if (a == "--help") {
        usage();
        return 0;
      } else if (speech::readSpeechOption(a, value, source)) {
      } else if (a == "--lang") {
        lang = value();
      } else if (a == "--pitch") {
        voice.pitch = std::stoi(value());
      } else if (a == "--range") {
        voice.pitch_range = std::stoi(value());
      } else if (a == "--data") {
        options.data_dir = value();
      } else if (a == "--out") {
        out = value();
      } else if (a == "--play") {
        play = true;
      } else if (a == "--phonemes") {
        phonemes = true;
      } else if (!a.empty() && a[0] == '-') {
        throw std::invalid_argument("unknown option " + a);
      } else if (text.empty()) {
        text = a;
      } else {
        throw std::invalid_argument("more than one TEXT argument");
      }
    }
    if (text.empty()) throw std::invalid_argument("no TEXT given");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal say: %s (see --help)\n", e.what());
    return 2;
  }
  try {
    speech::SpeechInput input = parseInline(text);
    input.lang = lang;
    if (!speech::hasWords(input)) throw speech::SpeechError("the text has no words to speak");
    std::string spoken_by;
    const speech::Utterance u = speech::speak(input, source, options, &spoken_by);
    std::printf("%zu samples at %d Hz, %.1f ms, by %s\n", u.pcm.size(), u.sample_rate_hz,
                u.durationMs(), spoken_by.c_str());
    for (const auto& p : u.phrases)
      std::printf("phrase  %8.1f %8.1f  words %zu..%zu\n", p.time.begin_ms, p.time.end_ms,
                  p.first_word, p.first_word + p.word_count - 1);
    for (const auto& w : u.words)
      std::printf("word    %8.1f %8.1f  %s\n", w.time.begin_ms, w.time.end_ms, w.text.c_str());
    if (phonemes)
      for (const auto& p : u.phonemes)
        std::printf("phoneme %8.1f %8.1f  %s\n", p.time.begin_ms, p.time.end_ms, p.name.c_str());
    for (const auto& m : u.markers)
      std::printf("marker  %8.1f           %s%s\n", m.time_ms, m.id.c_str(),
                  m.chunkborder ? " (chunk border)" : "");
    if (!out.empty()) {
      speech::writeWav(out, u.pcm, u.sample_rate_hz);
      std::printf("wrote %s\n", out.c_str());
    }
    if (play) {
      const auto r = speech::play(u.pcm, u.sample_rate_hz, speech::realtimeNowNs() + 200'000'000);
      std::printf("%s\n", r.message.c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "coverbal say: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace coverbal::cli
