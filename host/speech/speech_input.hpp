// The speech of one utterance as the MURML parser hands it over: plain text segments interleaved
// with time markers (`<time id="t1"/>`, optionally `chunkborder="true"`). This is the input of
// every speech backend; it deliberately does not depend on the MURML parser.
#pragma once

#include <string>
#include <vector>

namespace coverbal::speech {

struct SpeechItem {
  enum class Kind { kText, kMarker };
  Kind kind = Kind::kText;
  std::string text;          // kText: UTF-8 speech text (plain, no markup)
  std::string marker_id;     // kMarker: the id of the <time> element
  bool chunkborder = false;  // kMarker: this marker closes an intonation phrase (chunk)
};

struct SpeechInput {
  std::vector<SpeechItem> items;
  // The language the text is written in (BCP 47, xml:lang of the MURML or BML), e.g. "de-DE";
  // empty: not given (the voice chosen on the command line speaks it).
  std::string lang;

  SpeechInput& text(std::string t) {
    items.push_back({SpeechItem::Kind::kText, std::move(t), {}, false});
    return *this;
  }
  SpeechInput& marker(std::string id, bool chunkborder = false) {
    items.push_back({SpeechItem::Kind::kMarker, {}, std::move(id), chunkborder});
    return *this;
  }
};

// The words of the input in speaking order: whitespace-separated tokens of the text segments,
// with leading/trailing punctuation removed and tokens without a letter or digit dropped. A
// marker always separates words (a marker inside a token splits it). `words_before_marker[i]` is
// the number of words that precede the i-th marker. Used by backends that align the text
// themselves (external durations) and by tests.
struct InputWords {
  std::vector<std::string> words;
  std::vector<std::size_t> words_before_marker;
};
InputWords splitWords(const SpeechInput& input);

// Throws SpeechError on an empty or duplicate marker id.
void checkMarkerIds(const SpeechInput& input);

}  // namespace coverbal::speech
