#include "host/conditions/conditions.hpp"

#include <libxml/parser.h>
#include <libxml/tree.h>

#include <algorithm>
#include <memory>
#include <set>
#include <stdexcept>

namespace coverbal::conditions {

std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

namespace {

std::vector<std::string> eligible(const Scenario& s) {
  std::vector<std::string> out;
  for (const auto& g : s.gestures)
    if (g.incongruent) out.push_back(g.id);
  return out;
}

std::set<std::string> chooseIncongruent(const Scenario& s, const IncongruentSelection& sel) {
  std::set<std::string> chosen;
  switch (sel.kind) {
    case IncongruentSelection::Kind::kDefault:
      chosen.insert(s.incongruent_default.begin(), s.incongruent_default.end());
      break;
    case IncongruentSelection::Kind::kExplicit:
      for (const auto& id : sel.ids) {
        const GestureSpec* g = s.gesture(id);
        if (!g) throw std::invalid_argument("no gesture '" + id + "' in scenario '" + s.name + "'");
        if (!g->incongruent)
          throw std::invalid_argument(
              "gesture '" + id + "' (" + toString(g->type) +
              ") has no incongruent variant; only deictic and iconic gestures do");
        if (!chosen.insert(id).second)
          throw std::invalid_argument("gesture '" + id + "' is selected twice");
      }
      break;
    case IncongruentSelection::Kind::kSeeded: {
      std::vector<std::string> pool = eligible(s);
      if (sel.count < 0 || static_cast<std::size_t>(sel.count) > pool.size())
        throw std::invalid_argument("cannot make " + std::to_string(sel.count) +
                                    " gestures incongruent: scenario '" + s.name + "' has " +
                                    std::to_string(pool.size()) + " deictic and iconic ones");
      // Partial Fisher–Yates; the modulo bias of a 64-bit draw over ≤ a few dozen items is < 1e-17.
      std::uint64_t state = sel.seed;
      for (std::size_t i = 0; i < static_cast<std::size_t>(sel.count); ++i) {
        const std::size_t j = i + static_cast<std::size_t>(splitmix64(state) % (pool.size() - i));
        std::swap(pool[i], pool[j]);
        chosen.insert(pool[i]);
      }
      break;
    }
  }
  return chosen;
}

}  // namespace

const char* toString(Condition c) {
  switch (c) {
    case Condition::kUnimodal:
      return "unimodal";
    case Condition::kCongruent:
      return "congruent";
    case Condition::kIncongruent:
      return "incongruent";
  }
  return "?";
}

std::optional<Condition> parseConditionArg(std::string_view s) {
  if (s == "unimodal" || s == "1") return Condition::kUnimodal;
  if (s == "congruent" || s == "2") return Condition::kCongruent;
  if (s == "incongruent" || s == "3") return Condition::kIncongruent;
  return std::nullopt;
}

const char* toString(GestureDecision::Action a) {
  switch (a) {
    case GestureDecision::Action::kStripped:
      return "stripped";
    case GestureDecision::Action::kAsWritten:
      return "as_written";
    case GestureDecision::Action::kIncongruent:
      return "incongruent";
  }
  return "?";
}

const GestureDecision* ConditionPlan::decision(std::string_view gesture_id) const {
  for (const auto& d : gestures)
    if (d.gesture_id == gesture_id) return &d;
  return nullptr;
}

ConditionPlan planCondition(const Scenario& s, Condition c, const IncongruentSelection& sel) {
  if (c != Condition::kIncongruent && sel.kind != IncongruentSelection::Kind::kDefault)
    throw std::invalid_argument(
        std::string("a selection of incongruent gestures has no meaning in the ") + toString(c) +
        " condition");
  const std::set<std::string> chosen =
      c == Condition::kIncongruent ? chooseIncongruent(s, sel) : std::set<std::string>{};
  ConditionPlan plan;
  plan.condition = c;
  for (const auto& g : s.gestures) {
    GestureDecision d;
    d.gesture_id = g.id;
    d.utterance = g.utterance;
    if (c == Condition::kUnimodal) {
      d.action = GestureDecision::Action::kStripped;
      d.note = "stripped (speech only)";
    } else if (chosen.count(g.id)) {
      d.action = GestureDecision::Action::kIncongruent;
      d.transform = g.incongruent->transform;
      d.replace = g.incongruent->replace;
      if (g.type == GestureType::kDeictic)
        d.note = std::string(toString(*d.transform)) + ": points at " + g.incongruent->target +
                 " instead of " + g.target;
      else
        d.note = std::string(toString(*d.transform)) + ": shows " + g.incongruent->meaning +
                 " instead of " + g.meaning;
      ++plan.incongruent;
    } else {
      d.action = GestureDecision::Action::kAsWritten;
      d.note = "as written";
    }
    plan.gestures.push_back(std::move(d));
  }
  return plan;
}

namespace {

std::string str(const xmlChar* s) {
  return s ? reinterpret_cast<const char*>(s) : "";
}

void substitute(xmlNode* n, const std::vector<Replacement>& replace) {
  for (xmlAttr* a = n->properties; a; a = a->next) {
    xmlChar* v = xmlNodeListGetString(n->doc, a->children, 1);
    const std::string text = str(v);
    xmlFree(v);
    for (const auto& r : replace)
      if (text == r.from) {  // simultaneous: matched against the text as written, first match wins
        xmlSetProp(n, a->name, BAD_CAST r.to.c_str());
        break;
      }
  }
  for (xmlNode* c = n->children; c; c = c->next)
    if (c->type == XML_ELEMENT_NODE) substitute(c, replace);
}

}  // namespace

std::string applyToMurml(std::string_view murml, const ConditionPlan& plan,
                         std::string_view utterance_id) {
  std::unique_ptr<xmlDoc, decltype(&xmlFreeDoc)> doc(
      xmlReadMemory(murml.data(), static_cast<int>(murml.size()), "utterance.murml", nullptr,
                    XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING),
      xmlFreeDoc);
  if (!doc)
    throw std::runtime_error("applyToMurml: the utterance '" + std::string(utterance_id) +
                             "' is not well-formed XML");
  xmlNode* root = xmlDocGetRootElement(doc.get());
  for (xmlNode* utt = root ? root->children : nullptr; utt; utt = utt->next) {
    if (utt->type != XML_ELEMENT_NODE || str(utt->name) != "utterance") continue;
    for (xmlNode* bs = utt->children; bs;) {
      xmlNode* next_bs = bs->next;
      if (bs->type == XML_ELEMENT_NODE && str(bs->name) == "behaviorspec") {
        bool any_left = false;
        for (xmlNode* g = bs->children; g;) {
          xmlNode* next = g->next;
          if (g->type == XML_ELEMENT_NODE && str(g->name) == "gesture") {
            xmlChar* idv = xmlGetProp(g, BAD_CAST "id");
            const std::string id = str(idv);
            xmlFree(idv);
            const GestureDecision* d = plan.decision(id);
            const bool strip = plan.condition == Condition::kUnimodal ||
                               (d && d->action == GestureDecision::Action::kStripped);
            if (strip) {
              xmlUnlinkNode(g);
              xmlFreeNode(g);
            } else {
              if (d && d->action == GestureDecision::Action::kIncongruent)
                substitute(g, d->replace);
              any_left = true;
            }
          }
          g = next;
        }
        if (!any_left) {
          xmlUnlinkNode(bs);
          xmlFreeNode(bs);
        }
      }
      bs = next_bs;
    }
  }
  xmlChar* out = nullptr;
  int size = 0;
  xmlDocDumpMemoryEnc(doc.get(), &out, &size, "UTF-8");
  std::string text(reinterpret_cast<const char*>(out), static_cast<std::size_t>(size));
  xmlFree(out);
  return text;
}

}  // namespace coverbal::conditions
