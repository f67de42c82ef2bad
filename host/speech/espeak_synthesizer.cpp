#include "host/speech/espeak_synthesizer.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <memory>
#include <mutex>
#include <string_view>

#include "host/speech/child_process.hpp"
#include "host/speech/synthesis_zygote.hpp"
#include "host/speech/speech_error.hpp"
#include "host/speech/worker_protocol.hpp"

#ifndef COVERBAL_TTS_WORKER_BUILD_PATH
#define COVERBAL_TTS_WORKER_BUILD_PATH ""
#endif

namespace coverbal::speech {

namespace {

bool isFile(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode);
}

// Checks UTF-8 well-formedness and rejects control characters other than whitespace.
void checkText(std::string_view t, std::size_t item) {
  auto fail = [&](std::size_t at, const char* why) {
    throw SpeechError("speech text segment " + std::to_string(item) + ", byte " +
                      std::to_string(at) + ": " + why);
  };
  for (std::size_t i = 0; i < t.size();) {
    const auto c = static_cast<unsigned char>(t[i]);
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7F)
        fail(i, "control character");
      ++i;
      continue;
    }
    std::size_t n = 0;
    std::uint32_t cp = 0;
    if ((c & 0xE0) == 0xC0) {
      n = 1;
      cp = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      n = 2;
      cp = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      n = 3;
      cp = c & 0x07;
    } else
      fail(i, "invalid UTF-8 lead byte");
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= t.size()) fail(i, "truncated UTF-8 sequence");
      const auto d = static_cast<unsigned char>(t[i + k]);
      if ((d & 0xC0) != 0x80) fail(i, "invalid UTF-8 continuation byte");
      cp = (cp << 6) | (d & 0x3F);
    }
    if ((n == 1 && cp < 0x80) || (n == 2 && cp < 0x800) || (n == 3 && cp < 0x10000) ||
        cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF))
      fail(i, "overlong or invalid UTF-8 code point");
    i += n + 1;
  }
}

bool isClauseEnd(char c) {
  return c == '.' || c == ',' || c == ';' || c == ':' || c == '!' || c == '?';
}

// Byte offset of each code point in `s`, plus s.size() at the end.
std::vector<std::size_t> codePointOffsets(const std::string& s) {
  std::vector<std::size_t> off;
  for (std::size_t i = 0; i < s.size(); ++i)
    if ((static_cast<unsigned char>(s[i]) & 0xC0) != 0x80) off.push_back(i);
  off.push_back(s.size());
  return off;
}

std::string stripPunctuation(const std::string& w) {
  std::size_t b = 0, e = w.size();
  auto punct = [](char c) {
    return static_cast<unsigned char>(c) < 0x80 && std::ispunct(static_cast<unsigned char>(c));
  };
  while (b < e && punct(w[b])) ++b;
  while (e > b && punct(w[e - 1])) --e;
  return e > b ? w.substr(b, e - b) : w;
}

// The 0-based code point of each `<mark name="k"/>` buildSsml wrote (npos: not found).
std::vector<std::size_t> markCodePoints(const std::string& ssml,
                                        const std::vector<std::size_t>& cps,
                                        std::size_t n_markers) {
  std::vector<std::size_t> out(n_markers, std::string::npos);
  for (std::size_t k = 0; k < n_markers; ++k) {
    const std::string tag = "<mark name=\"" + std::to_string(k) + "\"/>";
    const std::size_t byte = ssml.find(tag);
    if (byte == std::string::npos) continue;
    out[k] = static_cast<std::size_t>(std::lower_bound(cps.begin(), cps.end(), byte) - cps.begin());
  }
  return out;
}

struct RawWord {
  std::int64_t sample = 0;
  std::size_t cp = 0;  // 0-based code point of the word in the SSML text
  std::string text;
  bool phrase_break = false;  // a clause ended before this word
};
struct RawPhoneme {
  std::int64_t begin = 0;
  std::string name;
  bool pause = false;
  std::ptrdiff_t cand_word = -1;  // the raw word whose WORD event precedes it
  std::ptrdiff_t word = -1;
};

Utterance buildTimeline(worker::Response&& resp, const std::string& ssml,
                        const SpeechInput& input) {
  Utterance u;
  u.sample_rate_hz = resp.sample_rate_hz;
  u.pcm = std::move(resp.pcm);
  const auto n_samples = static_cast<std::int64_t>(u.pcm.size());
  if (u.sample_rate_hz <= 0)
    throw SpeechError("espeak-ng reported sample rate " + std::to_string(u.sample_rate_hz));

  std::stable_sort(
      resp.events.begin(), resp.events.end(),
      [](const worker::Event& a, const worker::Event& b) { return a.sample < b.sample; });
  const std::vector<std::size_t> cps = codePointOffsets(ssml);
  const std::size_t n_cp = cps.size() - 1;

  std::vector<RawWord> raw_words;
  std::vector<RawPhoneme> ph;
  std::vector<std::int64_t> mark_sample;
  std::vector<bool> mark_seen;
  std::size_t n_markers = 0;
  for (const SpeechItem& it : input.items)
    n_markers += it.kind == SpeechItem::Kind::kMarker ? 1 : 0;
  mark_sample.assign(n_markers, 0);
  mark_seen.assign(n_markers, false);
  bool pending_break = false;
  for (const worker::Event& ev : resp.events) {
    const std::int64_t s = std::clamp<std::int64_t>(ev.sample, 0, n_samples);
    switch (ev.type) {
      case worker::EventType::kWord: {
        RawWord w;
        w.sample = s;
        auto b = static_cast<std::size_t>(std::max(ev.text_position - 1, 0));
        const auto e = std::min(n_cp, b + static_cast<std::size_t>(std::max(ev.length, 0)));
        // espeak-ng reports a word after a sentence's end and a <mark/> one character late
        // ("this big. <mark/>And" gives "nd"): the start moves back over the letters and
        // digits (and UTF-8 sequences) the word began with.
        while (b > 0 && b <= n_cp) {
          const auto prev = static_cast<unsigned char>(ssml[cps[b - 1]]);
          if (!(std::isalnum(prev) || prev >= 0x80)) break;
          --b;
        }
        w.cp = b;
        if (b < e) w.text = stripPunctuation(ssml.substr(cps[b], cps[e] - cps[b]));
        w.phrase_break = pending_break;
        pending_break = false;
        raw_words.push_back(std::move(w));
        break;
      }
      case worker::EventType::kPhoneme: {
        RawPhoneme p;
        p.begin = s;
        p.name = ev.name;
        p.pause = !p.name.empty() && p.name[0] == '_';
        // Phonemes before the first WORD event (none seen in practice) belong to the first word.
        p.cand_word = raw_words.empty() ? 0 : static_cast<std::ptrdiff_t>(raw_words.size()) - 1;
        ph.push_back(std::move(p));
        break;
      }
      case worker::EventType::kEnd:
        pending_break = true;
        break;
      case worker::EventType::kMark: {
        char* end = nullptr;
        const unsigned long idx = std::strtoul(ev.name.c_str(), &end, 10);
        if (ev.name.empty() || *end != '\0' || idx >= n_markers)
          throw SpeechError("espeak-ng reported an unknown mark '" + ev.name + "'");
        mark_sample[idx] = s;
        mark_seen[idx] = true;
        break;
      }
      case worker::EventType::kSentence:
        break;
    }
  }
  if (raw_words.empty() || ph.empty())
    throw SpeechError("espeak-ng produced no words for the speech text");

  // Word membership: the non-pause phonemes after a word's WORD event; pauses inside that
  // range belong to the word, pauses outside belong to no word.
  std::vector<std::ptrdiff_t> first(raw_words.size(), -1), last(raw_words.size(), -1);
  for (std::size_t k = 0; k < ph.size(); ++k) {
    if (ph[k].pause) continue;
    const auto w = static_cast<std::size_t>(ph[k].cand_word);
    if (first[w] < 0) first[w] = static_cast<std::ptrdiff_t>(k);
    last[w] = static_cast<std::ptrdiff_t>(k);
  }
  for (std::size_t w = 0; w < raw_words.size(); ++w) {
    if (first[w] < 0) continue;
    for (auto k = first[w]; k <= last[w]; ++k)
      ph[static_cast<std::size_t>(k)].word = static_cast<std::ptrdiff_t>(w);
    // The word begins at its WORD event: extend the first phoneme back (never before the
    // previous phoneme's start).
    RawPhoneme& f = ph[static_cast<std::size_t>(first[w])];
    const std::int64_t floor_s =
        first[w] > 0 ? ph[static_cast<std::size_t>(first[w]) - 1].begin : 0;
    f.begin = std::max(std::min(f.begin, raw_words[w].sample), floor_s);
  }
  ph.front().begin = 0;

  // Phrase breaks: a new phrase starts after each clause END; a break before a soundless
  // (dropped) word carries over to the next word that has sound.
  std::vector<bool> breaks(raw_words.size(), false);
  bool carry = false;
  for (std::size_t w = 0; w < raw_words.size(); ++w) {
    carry = carry || raw_words[w].phrase_break;
    if (first[w] >= 0) {
      breaks[w] = carry;
      carry = false;
    }
  }

  // Contiguous spans; zero-length phonemes are dropped.
  std::vector<std::ptrdiff_t> new_word_index(raw_words.size(), -1);
  for (std::size_t k = 0; k < ph.size(); ++k) {
    const std::int64_t end = k + 1 < ph.size() ? ph[k + 1].begin : n_samples;
    const std::int64_t begin = std::min(ph[k].begin, end);
    if (end <= begin) continue;
    Phoneme p;
    p.name = ph[k].name;
    p.pause = ph[k].pause;
    p.time.begin_sample = begin;
    p.time.end_sample = end;
    if (ph[k].word >= 0) {
      const auto rw = static_cast<std::size_t>(ph[k].word);
      if (new_word_index[rw] < 0) {
        new_word_index[rw] = static_cast<std::ptrdiff_t>(u.words.size());
        Word w;
        w.text = raw_words[rw].text;
        w.first_phoneme = u.phonemes.size();
        w.time.begin_sample = begin;
        if (u.phrases.empty() || breaks[rw]) {
          Phrase phr;
          phr.first_word = u.words.size();
          phr.time.begin_sample = begin;
          u.phrases.push_back(phr);
        }
        w.phrase = u.phrases.size() - 1;
        u.phrases.back().word_count += 1;
        u.words.push_back(std::move(w));
      }
      p.word = new_word_index[rw];
      Word& w = u.words[static_cast<std::size_t>(p.word)];
      w.phoneme_count = u.phonemes.size() + 1 - w.first_phoneme;
      w.time.end_sample = end;
      u.phrases.back().time.end_sample = end;
    }
    u.phonemes.push_back(std::move(p));
  }
  if (u.words.empty()) throw SpeechError("espeak-ng produced no audible words for the speech text");

  // espeak-ng drops a mark that follows a sentence end ("Hello there. <mark/> In ..."): such a
  // mark is placed from the text instead, at the first word after it in the SSML (where the
  // next sentence starts; the sentence pause lies before it), or at the end of the audio.
  const std::vector<std::size_t> mark_cp = markCodePoints(ssml, cps, n_markers);
  for (std::size_t k = 0; k < n_markers; ++k) {
    if (mark_seen[k]) continue;
    if (mark_cp[k] == std::string::npos)
      throw SpeechError("espeak-ng did not report marker " + std::to_string(k) +
                        " and it is not in the SSML text");
    mark_sample[k] = n_samples;
    for (const RawWord& w : raw_words)
      if (w.cp > mark_cp[k]) {
        mark_sample[k] = w.sample;
        break;
      }
    mark_seen[k] = true;
  }

  // Markers, in input order.
  std::size_t mi = 0;
  for (const SpeechItem& it : input.items) {
    if (it.kind != SpeechItem::Kind::kMarker) continue;
    const std::int64_t s = mark_sample[mi];
    Marker m;
    m.id = it.marker_id;
    m.chunkborder = it.chunkborder;
    if (!it.chunkborder) {
      auto next = std::find_if(u.words.begin(), u.words.end(),
                               [&](const Word& w) { return w.time.begin_sample >= s; });
      m.sample = next != u.words.end() ? next->time.begin_sample : u.words.back().time.end_sample;
    } else {
      std::ptrdiff_t prev = -1;
      for (std::size_t w = 0; w < u.words.size(); ++w)
        if (u.words[w].time.begin_sample < s) prev = static_cast<std::ptrdiff_t>(w);
      if (prev >= 0) {
        const Word& w = u.words[static_cast<std::size_t>(prev)];
        const Phrase& phr = u.phrases[w.phrase];
        if (phr.first_word + phr.word_count != static_cast<std::size_t>(prev) + 1)
          throw SpeechError("espeak-ng did not end an intonation phrase at chunk border '" +
                            it.marker_id + "' (after word '" + w.text + "')");
        m.sample = w.time.end_sample;
      }
    }
    u.markers.push_back(std::move(m));
    ++mi;
  }
  retime(u);
  validateTimeline(u);
  return u;
}

std::string exeDir() {
  char buf[4096];
  const ssize_t n = ::readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n <= 0) return {};
  std::string p(buf, static_cast<std::size_t>(n));
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? std::string{} : p.substr(0, slash);
}

}  // namespace

std::string buildSsml(const SpeechInput& input) {
  checkMarkerIds(input);
  std::string out;
  bool words_since_border = false;  // text with a word since the last chunk border
  char last_visible = '\0';
  std::size_t marker_index = 0;
  for (std::size_t i = 0; i < input.items.size(); ++i) {
    const SpeechItem& it = input.items[i];
    if (it.kind == SpeechItem::Kind::kText) {
      checkText(it.text, i);
      for (char c : it.text) {
        switch (c) {
          case '&':
            out += "&amp;";
            break;
          case '<':
            out += "&lt;";
            break;
          case '>':
            out += "&gt;";
            break;
          case '\t':
          case '\n':
          case '\r':
            out += ' ';
            break;
          default:
            out += c;
        }
        if (c != ' ' && c != '\t' && c != '\n' && c != '\r') {
          last_visible = c;
          if (!isClauseEnd(c)) words_since_border = true;
        }
      }
      continue;
    }
    if (it.chunkborder) {
      // espeak ends an intonation phrase (clause) only at punctuation.
      if (words_since_border && !isClauseEnd(last_visible)) out += ',';
      words_since_border = false;
    }
    // Spaces on both sides: a marker is always a word boundary.
    out += " <mark name=\"" + std::to_string(marker_index++) + "\"/> ";
  }
  return out;
}

std::string resolveWorkerPath(const EspeakOptions& options) {
  if (!options.worker_path.empty()) return options.worker_path;
  if (const char* env = std::getenv("COVERBAL_TTS_WORKER"); env != nullptr && *env != '\0')
    return env;
  const std::string beside = exeDir() + "/coverbal-tts-worker";
  if (::access(beside.c_str(), X_OK) == 0) return beside;
  return COVERBAL_TTS_WORKER_BUILD_PATH;
}

std::string resolveDataDir(const EspeakOptions& options) {
  std::string dir = options.data_dir;
  const char* origin = "data directory";
  if (dir.empty()) {
    const char* env = std::getenv("ESPEAK_DATA_PATH");
    if (env == nullptr || *env == '\0') return {};
    dir = env;
    origin = "ESPEAK_DATA_PATH";
  }
  if (isFile(dir + "/phontab")) return dir;
  if (isFile(dir + "/espeak-ng-data/phontab")) return dir + "/espeak-ng-data";
  // libespeak-ng silently falls back to its built-in path when a given one is wrong; refuse
  // instead, so a misconfigured robot does not speak with unexpected data.
  throw SpeechError(std::string("espeak-ng ") + origin + " '" + dir +
                    "' holds no espeak-ng data (no phontab in it or in its espeak-ng-data/)");
}

Utterance synthesize(const SpeechInput& input, const EspeakVoice& voice,
                     const EspeakOptions& options) {
  if (voice.rate_wpm < 80 || voice.rate_wpm > 450)
    throw SpeechError("speech rate " + std::to_string(voice.rate_wpm) +
                      " wpm outside espeak-ng's 80..450");
  if (voice.pitch < 0 || voice.pitch > 100)
    throw SpeechError("pitch " + std::to_string(voice.pitch) + " outside 0..100");
  if (voice.pitch_range < 0 || voice.pitch_range > 100)
    throw SpeechError("pitch range " + std::to_string(voice.pitch_range) + " outside 0..100");
  if (voice.name.empty() || voice.name.find_first_of(" \t\n/") != std::string::npos)
    throw SpeechError("voice name '" + voice.name + "' is empty or holds spaces or slashes");
  if (options.timeout_ms <= 0) throw SpeechError("synthesis timeout must be positive");
  const InputWords words = splitWords(input);
  if (words.words.empty()) throw SpeechError("speech text has no words to speak");

  worker::Request req;
  req.data_dir = resolveDataDir(options);
  req.voice = voice.name;
  req.rate_wpm = voice.rate_wpm;
  req.pitch = voice.pitch;
  req.pitch_range = voice.pitch_range;
  req.ssml = buildSsml(input);

  const std::string program = resolveWorkerPath(options);
  if (program.empty()) throw SpeechError("no synthesis worker program (set COVERBAL_TTS_WORKER)");
  worker::Response resp;
  if (options.mode == WorkerMode::kZygote) {
    static std::mutex mutex;
    static std::map<std::string, std::unique_ptr<SynthesisZygote>> zygotes;
    std::string out;
    {
      const std::lock_guard<std::mutex> lock(mutex);
      // One zygote per (worker, data, voice): the zygote has the voice loaded already.
      const std::string key = program + '\0' + req.data_dir + '\0' + req.voice;
      auto& z = zygotes[key];
      if (!z) z = std::make_unique<SynthesisZygote>(program, req.data_dir, req.voice);
      out = z->run(worker::encode(req), options.timeout_ms);
    }
    try {
      resp = worker::decodeResponse(out);
    } catch (const SpeechError& e) {
      throw SpeechError("synthesis worker '" + program + "' (zygote child): " + e.what());
    }
  } else {
    const ChildResult r =
        runChild(program, {}, worker::encode(req), options.timeout_ms, std::size_t{1} << 30);
    auto describe = [&] {
      std::string msg =
          "synthesis worker '" + program + "' " + describeOutcome(r, options.timeout_ms);
      if (!r.err.empty())
        msg += "; its stderr: " + r.err.substr(r.err.size() > 2000 ? r.err.size() - 2000 : 0);
      return msg;
    };
    if (r.timed_out || r.output_overflow || !r.exited) throw SpeechError(describe());
    try {
      resp = worker::decodeResponse(r.out);
    } catch (const SpeechError& e) {
      throw SpeechError(describe() + "; " + e.what());
    }
  }
  if (!resp.ok) throw SpeechError("espeak-ng synthesis failed: " + resp.error);
  return buildTimeline(std::move(resp), req.ssml, input);
}

}  // namespace coverbal::speech
