// Where an utterance's speech comes from, for every command that plans or performs one (plan,
// perform, study, say): nothing (a gesture-only utterance is silence), a TTS's own audio and
// phone durations (MaryTTS, MBROLA or any other, through external_durations.hpp), or espeak-ng
// in the language the text is written in.
#pragma once

#include <functional>
#include <string>

#include "host/speech/espeak_synthesizer.hpp"
#include "host/speech/speech_input.hpp"
#include "host/speech/utterance.hpp"

namespace coverbal::speech {

struct SpeechSource {
  EspeakVoice voice;
  // Whether voice.name was chosen by the user (--voice): it then speaks text whose xml:lang is
  // its own language (--voice en-us for xml:lang="en"); text in another language gets that
  // language's voice.
  bool voice_given = false;
  // Speech made elsewhere: the WAV and its durations file (REALISED_DURATIONS or .pho). Both or
  // neither; when given, espeak-ng is not used.
  std::string audio_path;
  std::string durations_path;
  bool external() const { return !audio_path.empty() || !durations_path.empty(); }
};

// Whether the input has any word to speak (splitWords is not empty).
bool hasWords(const SpeechInput& input);

// A timeline without speech: no words, phonemes, phrases or audio; every marker at sample 0.
// The plan time of a gesture-only utterance (ACE's absolute <timing>) is then the motion's.
Utterance silence(const SpeechInput& input, int sample_rate_hz = 22050);

// The espeak-ng voice names to try, best first, for text in `input.lang` (BCP 47): the full
// tag, then its primary language ("de-DE" → "de-DE", "de"); the user's voice alone where no
// language is given or the user's voice is of that language. Case as given (espeak-ng matches
// names case-insensitively).
std::vector<std::string> voiceCandidates(const SpeechInput& input, const SpeechSource& source);

// The speech of `input`: silence() when it has no words, else the external audio and durations
// when the source names them, else espeak-ng with the first voice of voiceCandidates() it has.
// `spoken_by` (if given) gets what spoke it: "espeak-ng de at 175 wpm (xml:lang de-DE)",
// "external FILE.wav (durations FILE)", "none (gesture-only utterance)". Throws SpeechError
// (with file:line for a durations file) for what cannot be spoken: a language espeak-ng has no
// voice for, a source that names only one of audio and durations, …
Utterance speak(const SpeechInput& input, const SpeechSource& source,
                const EspeakOptions& options = {}, std::string* spoken_by = nullptr);

// The speech options every command shares: --voice NAME, --rate WPM, --durations FILE,
// --audio FILE.wav. Returns whether `arg` is one of them, taking its value from `value()` (which
// throws for a missing value). Throws std::invalid_argument for a bad value.
bool readSpeechOption(const std::string& arg, const std::function<std::string()>& value,
                      SpeechSource& source);
// Their lines for a command's --help.
extern const char* const kSpeechOptionsHelp;

}  // namespace coverbal::speech
