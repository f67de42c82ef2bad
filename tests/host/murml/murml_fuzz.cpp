// libFuzzer target: arbitrary bytes into the MURML parser (ACE utterances, murml-description, BML,
// gesture lexicons). The parser must never crash, leak or hang; every document it accepts must
// dump to JSON, and each of its values must read back to itself from its canonical text. Lexicon
// references resolve without crashing both ways: an accepted utterance against a fixed lexicon,
// an accepted lexicon under a fixed utterance naming its entries.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "host/murml/json_dump.hpp"
#include "host/murml/lexicon.hpp"
#include "host/murml/parser.hpp"

namespace {

void checkValue(const coverbal::murml::Value& v) {
  const auto again = coverbal::murml::parseValue(v.kind, coverbal::murml::format(v.data));
  if (!again.data || coverbal::murml::format(*again.data) != coverbal::murml::format(v.data))
    std::abort();
}

void checkTree(const coverbal::murml::Constraint& c) {
  if (c.value) checkValue(*c.value);
  for (const auto& e : c.elements)
    for (const auto& dv : e.values) checkValue(dv.value);
  for (const auto& k : c.children) checkTree(k);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  coverbal::murml::ParseOptions options;
  options.max_bytes = 1u << 16;
  const auto r = coverbal::murml::parse(std::string_view(reinterpret_cast<const char*>(data), size),
                                        "fuzz", options);
  if (r.document) {
    (void)coverbal::murml::toJson(*r.document, r.diagnostics);
    for (const auto& u : r.document->utterances)
      for (const auto& g : u.gestures)
        for (const auto& c : g.constraints) checkTree(c);
    for (const auto& g : r.document->lexicon)
      for (const auto& c : g.constraints) checkTree(c);
    using coverbal::murml::Lexicon;
    static const Lexicon fixed = [] {
      auto l = coverbal::murml::parse(
          "<gestures><gesture id=\"e1\" scope=\"right_arm\"><function name=\"f\"/><constraints>"
          "<static slot=\"HandShape\" value=\"BSfist\"/></constraints></gesture>"
          "<gesture id=\"e2\" scope=\"face\"><function name=\"smile\"/><constraints>"
          "<static slot=\"HandShape\" value=\"BSfist\"/></constraints></gesture></gestures>",
          "fixed.xml");
      if (!l.document) std::abort();
      return Lexicon{"fixed.xml", l.document->lexicon};
    }();
    if (r.document->dialect == coverbal::murml::Dialect::kLexicon) {
      std::string refs;
      for (const auto& e : r.document->lexicon) {
        refs +=
            "<behaviorspec><gesture id=\"g\" lexeme=\"x\"><affiliate onset=\"t1\"/>"
            "</gesture></behaviorspec>";
        (void)e;
      }
      auto u = coverbal::murml::parse(
          "<definition><utterance><specification>a <time id=\"t1\"/> b</specification>" + refs +
              "</utterance></definition>",
          "refs.murml");
      if (u.document) {
        std::size_t i = 0;
        for (auto& g : u.document->utterances.at(0).gestures)
          g.lexeme = r.document->lexicon[i++].id;
        (void)coverbal::murml::resolveLexicon(*u.document, {Lexicon{"fuzz", r.document->lexicon}});
      }
    } else {
      coverbal::murml::Document d = *r.document;
      (void)coverbal::murml::resolveLexicon(d, {fixed});
    }
  }
  return 0;
}
