#include "host/speech/speech_source.hpp"

#include <cctype>
#include <stdexcept>

#include "host/speech/external_durations.hpp"
#include "host/speech/speech_error.hpp"

namespace coverbal::speech {

const char* const kSpeechOptionsHelp =
    "  --voice NAME           espeak-ng voice (default en; text with an xml:lang of another\n"
    "                         language is spoken by that language's voice)\n"
    "  --rate WPM             speech rate, words per minute (default 175)\n"
    "  --durations FILE --audio FILE.wav   speech made by another TTS (MaryTTS\n"
    "                         REALISED_DURATIONS or an MBROLA .pho, and its WAV) instead\n"
    "                         of espeak-ng\n";

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// "de-DE" → "de"; "en_US" → "en".
std::string primaryLanguage(const std::string& tag) {
  return lower(tag.substr(0, tag.find_first_of("-_")));
}

// The worker's refusal of a voice it does not have (espeak_worker_main.cpp, prepare()).
bool voiceNotFound(const SpeechError& e) {
  const std::string m = e.what();
  return m.find("voice '") != std::string::npos && m.find("' not found") != std::string::npos;
}

}  // namespace

bool hasWords(const SpeechInput& input) {
  return !splitWords(input).words.empty();
}

Utterance silence(const SpeechInput& input, int sample_rate_hz) {
  if (sample_rate_hz <= 0) throw SpeechError("silence needs a positive sample rate");
  checkMarkerIds(input);
  Utterance u;
  u.sample_rate_hz = sample_rate_hz;
  for (const SpeechItem& item : input.items)
    if (item.kind == SpeechItem::Kind::kMarker)
      u.markers.push_back({item.marker_id, item.chunkborder, 0, 0.0});
  validateTimeline(u);
  return u;
}

std::vector<std::string> voiceCandidates(const SpeechInput& input, const SpeechSource& source) {
  std::string tag = input.lang;
  for (char& c : tag)
    if (c == '_') c = '-';
  if (tag.empty() ||
      (source.voice_given && primaryLanguage(source.voice.name) == primaryLanguage(tag)))
    return {source.voice.name};
  std::vector<std::string> out{tag};
  const std::string primary = primaryLanguage(tag);
  if (lower(tag) != primary) out.push_back(primary);
  return out;
}

Utterance speak(const SpeechInput& input, const SpeechSource& source, const EspeakOptions& options,
                std::string* spoken_by) {
  if (source.external() && (source.audio_path.empty() || source.durations_path.empty()))
    throw SpeechError(source.audio_path.empty()
                          ? "--durations " + source.durations_path + " needs --audio FILE.wav"
                          : "--audio " + source.audio_path + " needs --durations FILE");
  if (!hasWords(input)) {
    if (source.external())
      throw SpeechError("the utterance has no speech, but --audio and --durations were given");
    if (spoken_by) *spoken_by = "none (gesture-only utterance)";
    return silence(input);
  }
  if (source.external()) {
    if (spoken_by)
      *spoken_by = "external " + source.audio_path + " (durations " + source.durations_path + ")";
    return loadExternalDurations(input, source.audio_path, source.durations_path);
  }
  const std::vector<std::string> names = voiceCandidates(input, source);
  for (std::size_t i = 0; i < names.size(); ++i) {
    EspeakVoice v = source.voice;
    v.name = names[i];
    try {
      Utterance u = synthesize(input, v, options);
      if (spoken_by) {
        *spoken_by = "espeak-ng " + v.name + " at " + std::to_string(v.rate_wpm) + " wpm";
        if (!input.lang.empty()) *spoken_by += " (xml:lang " + input.lang + ")";
      }
      return u;
    } catch (const SpeechError& e) {
      if (!voiceNotFound(e) || names.size() == 1) throw;
      if (i + 1 == names.size())
        throw SpeechError("the text's xml:lang is '" + input.lang +
                          "', and espeak-ng has no voice for it (tried " + names.front() + " and " +
                          names.back() +
                          "); install its voice or give the language's voice with --voice");
    }
  }
  throw SpeechError("no voice to speak with");  // unreachable: names is never empty
}

bool readSpeechOption(const std::string& arg, const std::function<std::string()>& value,
                      SpeechSource& source) {
  if (arg == "--voice") {
    source.voice.name = value();
    source.voice_given = true;
  } else if (arg == "--rate") {
    const std::string v = value();
    std::size_t used = 0;
    int r = 0;
    try {
      r = std::stoi(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != v.size() || r < 80 || r > 450)
      throw std::invalid_argument("--rate takes words per minute, 80..450 (got '" + v + "')");
    source.voice.rate_wpm = r;
  } else if (arg == "--durations") {
    source.durations_path = value();
  } else if (arg == "--audio") {
    source.audio_path = value();
  } else {
    return false;
  }
  return true;
}

}  // namespace coverbal::speech
