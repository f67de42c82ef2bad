#include "host/murml/parser.hpp"

#include "host/murml/limits.hpp"

#include <libxml/SAX2.h>
#include <libxml/parser.h>
#include <libxml/parserInternals.h>
#include <libxml/tree.h>

#include <algorithm>
#include <span>
#include <array>
#include <cctype>
#include <cstring>
#include <deque>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <set>
#include <sstream>

namespace coverbal::murml {

namespace {

// "dir/gestures_Ok.xml" -> "gestures_Ok"; "" stays "" (a parse from memory without a name).
std::string fileStem(const std::string& path) {
  const auto slash = path.find_last_of('/');
  std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
  const auto dot = name.find_last_of('.');
  if (dot != std::string::npos && dot > 0) name.resize(dot);
  return name;
}

// Position of an element's start tag, recorded while libxml2 parses (its nodes keep only a line).
struct NodePos {
  int line = 0;
  int column = 0;
  std::string tag;  // the start tag's text from '<' up to (not including) its '>' or "/>"
};

struct SaxState {
  std::deque<NodePos> positions;  // stable addresses: node->_private points here
  // The first error libxml2 reports (later ones are mostly consequences of it).
  bool have_error = false;
  int error_line = 0;
  int error_column = 0;
  std::string error_message;
};

void structuredErrorHook(void* user, xmlErrorPtr e) {
  auto* ctxt = static_cast<xmlParserCtxtPtr>(user);
  auto* state = ctxt ? static_cast<SaxState*>(ctxt->_private) : nullptr;
  if (!state || !e || state->have_error || e->level < XML_ERR_ERROR) return;
  state->have_error = true;
  state->error_line = e->line;
  state->error_column = e->int2;
  state->error_message = e->message ? e->message : "malformed XML";
}

void startElementHook(void* ctx, const xmlChar* localname, const xmlChar* prefix,
                      const xmlChar* uri, int nb_namespaces, const xmlChar** namespaces,
                      int nb_attributes, int nb_defaulted, const xmlChar** attributes) {
  xmlSAX2StartElementNs(ctx, localname, prefix, uri, nb_namespaces, namespaces, nb_attributes,
                        nb_defaulted, attributes);
  auto* ctxt = static_cast<xmlParserCtxtPtr>(ctx);
  auto* state = static_cast<SaxState*>(ctxt->_private);
  if (!state || !ctxt->node || !ctxt->input || !ctxt->input->cur || !ctxt->input->base) return;
  // The parser has read the whole start tag and stands at its '>' or "/>"; '<' cannot occur
  // inside a start tag, so the last '<' before the cursor opens it.
  const xmlChar* base = ctxt->input->base;
  const xmlChar* cur = ctxt->input->cur;
  const xmlChar* lt = cur;
  while (lt > base && *lt != '<') --lt;
  NodePos pos;
  pos.tag.assign(reinterpret_cast<const char*>(lt), static_cast<std::size_t>(cur - lt));
  int newlines = 0;
  for (const xmlChar* p = lt; p < cur; ++p) newlines += (*p == '\n');
  pos.line = ctxt->input->line - newlines;
  if (newlines == 0) {
    pos.column = std::max(1, ctxt->input->col - static_cast<int>(cur - lt));
  } else {
    const xmlChar* ls = lt;
    while (ls > base && ls[-1] != '\n') --ls;
    pos.column = static_cast<int>(lt - ls) + 1;
  }
  state->positions.push_back(std::move(pos));
  ctxt->node->_private = &state->positions.back();
}

std::string str(const xmlChar* s) {
  return s ? std::string(reinterpret_cast<const char*>(s)) : std::string();
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

std::string trimmed(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return std::string(s);
}

std::string joinNames(std::initializer_list<const char*> names) {
  std::string s;
  for (const char* n : names) {
    if (!s.empty()) s += ", ";
    s += "<";
    s += n;
    s += ">";
  }
  return s;
}

struct XmlDocDeleter {
  void operator()(xmlDoc* d) const { xmlFreeDoc(d); }
};
struct XmlCtxtDeleter {
  void operator()(xmlParserCtxt* c) const { xmlFreeParserCtxt(c); }
};

// BML behaviours that are not MURML: accepted and ignored (with a warning).
const std::set<std::string> kOtherBmlBehaviours = {
    "gesture",    "gaze",       "gazeShift", "head",     "headDirectionShift", "face",
    "faceLexeme", "faceFacs",   "faceShift", "posture",  "postureShift",       "pointing",
    "locomotion", "constraint", "wait",      "required", "feedback",           "description"};

// BML 1.0's standard sync points of a behaviour.
constexpr std::array<const char*, 7> kBmlSyncPoints = {
    "start", "ready", "strokeStart", "stroke", "strokeEnd", "relax", "end"};

// BML behaviours of body parts this robot lacks, and why they are not performed.
const std::map<std::string, std::string> kBehavioursTheRobotLacks = {
    {"face", "the robot has no face"},
    {"faceLexeme", "the robot has no face"},
    {"faceFacs", "the robot has no face"},
    {"faceShift", "the robot has no face"},
    {"locomotion", "the robot has no legs"},
    {"posture", "the robot's torso and legs do not move"},
    {"postureShift", "the robot's torso and legs do not move"}};

class Reader {
 public:
  Reader(std::string file, const ParseOptions& options, std::vector<Diagnostic>& diags)
      : file_(std::move(file)), options_(options), diags_(diags) {}

  struct El {
    xmlNodePtr node = nullptr;
    std::string path;
    int depth = 0;
    std::string name() const { return str(node->name); }
  };

  std::optional<Document> read(xmlDocPtr doc) {
    if (doc->intSubset && (doc->intSubset->entities || doc->intSubset->pentities)) {
      error(SourceLocation{file_, 1, 1, ""},
            "the DOCTYPE declares entities; entity declarations are not accepted in MURML");
      return std::nullopt;
    }
    xmlNodePtr root = xmlDocGetRootElement(doc);
    if (!root) {
      error(SourceLocation{file_, 1, 1, ""}, "the document has no root element");
      return std::nullopt;
    }
    Document d;
    d.file = file_;
    El r{root, "/" + str(root->name), 1};
    const std::string name = r.name();
    if (name == "definition") {
      d.dialect = Dialect::kAceUtterance;
      checkAttributes(r, {});
      for (const El& c : children(r)) {
        if (c.name() != "utterance") {
          unknownElement(c, {"utterance"});
        } else if (d.utterances.size() == limits::kMaxUtterances) {
          error(at(c), "a <definition> holds at most " + std::to_string(limits::kMaxUtterances) +
                           " utterances");
          break;
        } else {
          d.utterances.push_back(readUtterance(c));
        }
      }
      if (d.utterances.empty()) error(at(r), "<definition> holds no <utterance>");
    } else if (name == "utterance") {
      d.dialect = Dialect::kAceUtterance;
      d.utterances.push_back(readUtterance(r));
    } else if (name == "murml-description") {
      d.dialect = Dialect::kMurmlDescription;
      Utterance u;
      u.where = at(r);
      u.gestures.push_back(readMurmlDescription(r, /*speech=*/nullptr));
      // A lexicon-style file holds one unnamed gesture: it is known by its file's name
      // ("gestures_Ok" for gestures_Ok.xml) in every message and summary.
      if (u.gestures.back().id.empty()) u.gestures.back().id = fileStem(file_);
      d.utterances.push_back(std::move(u));
    } else if (name == "gestures") {
      d.dialect = Dialect::kLexicon;
      checkAttributes(r, {"id", "name"});
      std::set<std::string> ids;
      for (const El& c : children(r)) {
        if (c.name() != "gesture") {
          unknownElement(c, {"gesture"});
          continue;
        }
        Gesture g = readGesture(c, nullptr, /*in_lexicon=*/true);
        if (!g.id.empty() && !ids.insert(g.id).second)
          error(attrAt(c, "id"), "duplicate lexicon entry id '" + g.id + "'");
        d.lexicon.push_back(std::move(g));
      }
      if (d.lexicon.empty()) error(at(r), "<gestures> holds no <gesture>");
    } else if (name == "bml") {
      d.dialect = Dialect::kBml;
      d.utterances.push_back(readBml(r, d.bml_id));
    } else {
      error(at(r),
            "expected <definition> (ACE utterance), <murml-description>, <bml> or <gestures> (a "
            "gesture lexicon) as the root "
            "element, got <" +
                name + ">");
    }
    if (errors_ > 0) return std::nullopt;
    return d;
  }

 private:
  // --- diagnostics and locations ------------------------------------------------------------
  SourceLocation at(const El& e) const {
    SourceLocation l{file_, static_cast<int>(xmlGetLineNo(e.node)), 1, e.path};
    if (const auto* p = static_cast<const NodePos*>(e.node->_private)) {
      l.line = p->line;
      l.column = p->column;
    }
    return l;
  }

  // Location of attribute `name` in the element's start tag (the element's when not found).
  SourceLocation attrAt(const El& e, const char* name) const {
    SourceLocation l = at(e);
    const auto* p = static_cast<const NodePos*>(e.node->_private);
    if (!p) return l;
    const std::string& t = p->tag;
    const std::size_t n = std::strlen(name);
    for (std::size_t i = t.find(name); i != std::string::npos; i = t.find(name, i + 1)) {
      if (i == 0 || !isSpace(t[i - 1])) continue;
      std::size_t j = i + n;
      while (j < t.size() && isSpace(t[j])) ++j;
      if (j >= t.size() || t[j] != '=') continue;
      int line = l.line, col = l.column;
      for (std::size_t k = 0; k < i; ++k) {
        if (t[k] == '\n') {
          ++line;
          col = 1;
        } else {
          ++col;
        }
      }
      l.line = line;
      l.column = col;
      break;
    }
    l.path += "/@" + std::string(name);
    return l;
  }

  void error(SourceLocation where, std::string message) {
    ++errors_;
    diags_.push_back(Diagnostic{Severity::kError, std::move(where), std::move(message)});
  }
  void warning(SourceLocation where, std::string message) {
    diags_.push_back(Diagnostic{Severity::kWarning, std::move(where), std::move(message)});
  }
  void unknownElement(const El& e, std::initializer_list<const char*> expected) {
    const std::string parent = e.node->parent ? str(e.node->parent->name) : std::string();
    if (expected.size() == 0)
      error(at(e), "unknown element <" + e.name() + ">; <" + parent + "> takes no child elements");
    else
      error(at(e), "unknown element <" + e.name() + "> in <" + parent + ">; expected " +
                       joinNames(expected));
  }

  // --- attributes ---------------------------------------------------------------------------
  std::optional<std::string> attr(const El& e, const char* name) {
    for (xmlAttrPtr a = e.node->properties; a; a = a->next) {
      if (str(a->name) != name) continue;
      xmlChar* v = xmlNodeListGetString(e.node->doc, a->children, 1);
      std::string s = str(v);
      xmlFree(v);
      return s;
    }
    return std::nullopt;
  }

  std::optional<std::string> required(const El& e, const char* name,
                                      const std::string& expectation) {
    auto v = attr(e, name);
    if (!v)
      error(at(e),
            "<" + e.name() + "> lacks the required attribute '" + name + "' (" + expectation + ")");
    return v;
  }

  // Unknown attributes are ignored with a warning: real files carry engine-specific extras.
  // `also` (may be empty) is allowed beside `allowed`.
  void checkAttributes(const El& e, std::initializer_list<const char*> allowed,
                       std::span<const char* const> also = {}) {
    for (xmlAttrPtr a = e.node->properties; a; a = a->next) {
      // xml:lang, xml:space, xml:id, xml:base belong to XML itself (xml:lang is read where
      // speech is: it chooses the voice).
      if (a->ns && a->ns->prefix && str(a->ns->prefix) == "xml") continue;
      const std::string n = str(a->name);
      bool known = false;
      for (const char* k : allowed) known = known || n == k;
      for (const char* k : also) known = known || n == k;
      if (!known)
        warning(attrAt(e, n.c_str()),
                "attribute '" + n + "' of <" + e.name() + "> is not used; ignored");
    }
  }

  std::optional<double> numberAttr(const El& e, const char* name, bool require,
                                   const std::string& expectation) {
    const auto v = require ? required(e, name, expectation) : attr(e, name);
    if (!v) return std::nullopt;
    const auto x = parseNumber(*v);
    if (!x)
      error(attrAt(e, name),
            "attribute '" + std::string(name) + "' = '" + *v + "': expected " + expectation);
    return x;
  }

  // --- children -----------------------------------------------------------------------------
  // Element children with their paths. Text in element-only content is warned about; entity
  // references (which would need a DTD) are errors.
  std::vector<El> children(const El& e, bool text_allowed = false) {
    std::vector<El> out;
    std::map<std::string, int> count;
    for (xmlNodePtr c = e.node->children; c; c = c->next)
      if (c->type == XML_ELEMENT_NODE) ++count[str(c->name)];
    std::map<std::string, int> seen;
    for (xmlNodePtr c = e.node->children; c; c = c->next) {
      if (c->type == XML_ELEMENT_NODE) {
        const std::string n = str(c->name);
        const int k = ++seen[n];
        El ce{c, e.path + "/" + n + (count[n] > 1 ? "[" + std::to_string(k) + "]" : ""),
              e.depth + 1};
        if (ce.depth > options_.max_depth) {
          error(at(ce),
                "elements nest deeper than " + std::to_string(options_.max_depth) + " levels");
          continue;
        }
        out.push_back(std::move(ce));
      } else if (c->type == XML_ENTITY_REF_NODE) {
        error(at(e), "entity reference '&" + str(c->name) + ";' in <" + e.name() +
                         ">; only the predefined XML entities are accepted");
      } else if (!text_allowed && (c->type == XML_TEXT_NODE || c->type == XML_CDATA_SECTION_NODE)) {
        const std::string t = trimmed(str(c->content));
        if (!t.empty())
          warning(at(e), "text '" + t.substr(0, 40) + "' in <" + e.name() +
                             "> is not MURML content; ignored");
      }
    }
    return out;
  }

  // The text content of an element that holds only text (posture).
  std::string textOf(const El& e) {
    std::string s;
    for (xmlNodePtr c = e.node->children; c; c = c->next) {
      if (c->type == XML_TEXT_NODE || c->type == XML_CDATA_SECTION_NODE)
        s += str(c->content);
      else if (c->type == XML_ELEMENT_NODE)
        unknownElement(El{c, e.path + "/" + str(c->name), e.depth + 1}, {});
      else if (c->type == XML_ENTITY_REF_NODE)
        error(at(e), "entity reference '&" + str(c->name) + ";' in <" + e.name() + ">");
    }
    return s;
  }

  // --- ACE utterance ------------------------------------------------------------------------
  Utterance readUtterance(const El& e) {
    Utterance u;
    u.where = at(e);
    checkAttributes(e, {"id"});
    const auto kids = children(e);
    // Speech first: affiliates refer to its time ids.
    for (const El& c : kids)
      if (c.name() == "specification") {
        if (!u.speech.empty())
          error(at(c), "an <utterance> holds at most one <specification>");
        else
          u.speech.push_back(readSpeech(c, "", "time"));
      }
    const Speech* speech = u.speech.empty() ? nullptr : &u.speech.front();
    for (const El& c : kids) {
      const std::string n = c.name();
      if (n == "specification") continue;
      if (n == "behaviorspec") {
        checkAttributes(c, {"id"});
        const std::string id = attr(c, "id").value_or("");
        bool any = false;
        for (const El& g : children(c)) {
          if (g.name() == "gesture") {
            Gesture gesture = readGesture(g, speech);
            gesture.behaviorspec_id = id;
            u.gestures.push_back(std::move(gesture));
            any = true;
          } else {
            unknownElement(g, {"gesture"});
          }
        }
        if (!any) warning(at(c), "<behaviorspec> holds no <gesture>");
        if (u.gestures.size() > limits::kMaxGestures && any) {
          error(at(c),
                "an utterance holds at most " + std::to_string(limits::kMaxGestures) + " gestures");
          break;
        }
      } else {
        unknownElement(c, {"specification", "behaviorspec"});
      }
    }
    return u;
  }

  // Speech text with markers: ACE <specification> with <time id chunkborder/>, BML <text> with
  // <sync id/>.
  Speech readSpeech(const El& e, std::string id, const char* marker_name) {
    Speech s;
    s.id = std::move(id);
    s.where = at(e);
    if (xmlChar* lang = xmlNodeGetLang(e.node)) {
      s.lang = trimmed(str(lang));
      xmlFree(lang);
    }
    std::vector<std::string> tokens;
    std::map<std::string, int> seen;
    for (xmlNodePtr c = e.node->children; c; c = c->next) {
      if (c->type == XML_TEXT_NODE || c->type == XML_CDATA_SECTION_NODE) {
        std::istringstream in(str(c->content));
        std::string tk;
        while (in >> tk) tokens.push_back(tk);
      } else if (c->type == XML_ENTITY_REF_NODE) {
        error(at(e), "entity reference '&" + str(c->name) + ";' in the speech text");
      } else if (c->type == XML_ELEMENT_NODE) {
        const std::string n = str(c->name);
        El m{c, e.path + "/" + n + "[" + std::to_string(++seen[n]) + "]", e.depth + 1};
        if (n != marker_name) {
          unknownElement(m, {marker_name});
          continue;
        }
        checkAttributes(m, {"id", "chunkborder"});
        TimeMarker t;
        t.where = at(m);
        const auto mid = required(m, "id", "the marker's name, referred to by affiliates");
        if (!mid) continue;
        t.id = *mid;
        if (t.id.empty()) {
          error(attrAt(m, "id"), "empty marker id");
          continue;
        }
        if (const auto cb = attr(m, "chunkborder")) {
          if (*cb == "true")
            t.chunkborder = true;
          else if (*cb != "false")
            error(attrAt(m, "chunkborder"),
                  "chunkborder='" + *cb + "': expected \"true\" or \"false\"");
        }
        if (s.marker(t.id)) {
          error(attrAt(m, "id"), "duplicate marker id '" + t.id + "'");
          continue;
        }
        t.word_index = tokens.size();
        for (const El& inner : children(m)) unknownElement(inner, {});
        s.markers.push_back(std::move(t));
      }
    }
    std::vector<std::size_t> token_offset;
    for (const auto& tk : tokens) {
      if (!s.text.empty()) s.text += ' ';
      token_offset.push_back(s.text.size());
      s.text += tk;
      std::size_t b = 0, en = tk.size();
      while (b < en && std::ispunct(static_cast<unsigned char>(tk[b]))) ++b;
      while (en > b && std::ispunct(static_cast<unsigned char>(tk[en - 1]))) --en;
      s.words.push_back(tk.substr(b, en - b));
    }
    for (auto& m : s.markers)
      m.offset = m.word_index < token_offset.size() ? token_offset[m.word_index] : s.text.size();
    if (s.words.size() > limits::kMaxWords)
      error(at(e), "the speech has " + std::to_string(s.words.size()) + " words; at most " +
                       std::to_string(limits::kMaxWords) +
                       " (10 minutes at the fastest rate) are spoken in one utterance");
    return s;
  }

  static bool sameWord(std::string_view a, std::string_view b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (std::tolower(static_cast<unsigned char>(a[i])) !=
          std::tolower(static_cast<unsigned char>(b[i])))
        return false;
    return true;
  }

  // `in_lexicon`: an entry of a <gestures> lexicon (no timing of its own, no reference).
  Gesture readGesture(const El& e, const Speech* speech, bool in_lexicon = false) {
    Gesture g;
    g.where = at(e);
    if (in_lexicon)
      checkAttributes(e, {"id", "scope", "name", "priority"});
    else
      checkAttributes(e, {"id", "scope", "lexeme", "function"});
    g.id = required(e, "id", "the gesture's name").value_or("");
    g.scope = attr(e, "scope").value_or("");
    if (!in_lexicon) {
      const auto lexeme = attr(e, "lexeme"), function = attr(e, "function");
      if (lexeme && function)
        error(attrAt(e, "function"),
              "a <gesture> names a lexicon entry by lexeme or by "
              "function, not both");
      if (lexeme || function) {
        g.lexeme = trimmed(lexeme ? *lexeme : *function);
        g.lexeme_where = attrAt(e, lexeme ? "lexeme" : "function");
        if (g.lexeme.empty()) error(g.lexeme_where, "empty lexicon reference");
      }
    }
    bool have_constraints = false;
    for (const El& c : children(e)) {
      const std::string n = c.name();
      if (n == "affiliate") {
        if (g.affiliate || g.timing)
          error(at(c), "a <gesture> has one <affiliate> or one <timing>, not several");
        g.affiliate = readAffiliate(c, speech);
      } else if (n == "timing") {
        if (g.affiliate || g.timing)
          error(at(c), "a <gesture> has one <affiliate> or one <timing>, not several");
        checkAttributes(c, {"onset", "end"});
        AbsoluteTiming t;
        const auto on = numberAttr(c, "onset", true, "the stroke onset in seconds");
        const auto en = numberAttr(c, "end", true, "the stroke end in seconds");
        if (on && en) {
          t.onset_s = *on;
          t.end_s = *en;
          if (*on < 0 || *en < *on)
            error(at(c), "<timing> needs 0 <= onset <= end (got onset " + formatNumber(*on) +
                             " s, end " + formatNumber(*en) + " s)");
          else if (*en > limits::kMaxUtterance_s)
            error(attrAt(c, "end"), "<timing> end " + formatNumber(*en) +
                                        " s: an utterance lasts at most " +
                                        formatNumber(limits::kMaxUtterance_s) + " s (10 minutes)");
          else if (*en - *on > limits::kMaxGesture_s)
            error(at(c), "<timing> spans " + formatNumber(*en - *on) +
                             " s: a gesture lasts at most " + formatNumber(limits::kMaxGesture_s) +
                             " s");
        }
        g.timing = t;
      } else if (n == "function") {
        for (xmlAttrPtr a = c.node->properties; a; a = a->next)
          g.function[str(a->name)] = attr(c, str(a->name).c_str()).value_or("");
        const std::string t = trimmed(textOf(c));
        if (!t.empty()) g.function["text"] = t;
      } else if (n == "constraints") {
        checkAttributes(c, {});
        if (have_constraints) error(at(c), "a <gesture> has one <constraints>");
        if (!g.lexeme.empty())
          error(at(c), "gesture '" + g.id + "' refers to the lexicon ('" + g.lexeme +
                           "') and has <constraints> of its own: one or the other");
        have_constraints = true;
        const auto kids = children(c);
        for (const El& k : kids) readConstraintInto(k, g.constraints);
        if (kids.empty()) error(at(c), "<constraints> is empty; expected a constraint tree");
      } else {
        unknownElement(c, {"affiliate", "timing", "function", "constraints"});
      }
    }
    if (!have_constraints && g.lexeme.empty())
      error(at(e), in_lexicon ? "lexicon entry <gesture> lacks <constraints>"
                              : "<gesture> lacks <constraints> (or a lexeme=\"…\" or "
                                "function=\"…\" naming a lexicon entry)");
    if (in_lexicon && (g.affiliate || g.timing))
      error(at(e), "a lexicon entry has no timing of its own: its utterance times it");
    return g;
  }

  Affiliate readAffiliate(const El& e, const Speech* speech) {
    checkAttributes(e, {"onset", "end", "focus"});
    Affiliate a;
    a.onset = required(e, "onset", "the time id at which the affiliated words begin").value_or("");
    a.end = attr(e, "end").value_or("");
    a.focus = attr(e, "focus").value_or("");
    auto checkId = [&](const std::string& id, const char* which) {
      if (id.empty()) return;
      if (!speech) {
        error(attrAt(e, which),
              std::string("affiliate ") + which + " '" + id +
                  "' refers to a time id, but the utterance has no <specification>");
      } else if (!speech->marker(id)) {
        error(attrAt(e, which), std::string("affiliate ") + which + " '" + id +
                                    "' names no <time id> of the speech" + knownIds(*speech));
      }
    };
    checkId(a.onset, "onset");
    checkId(a.end, "end");
    if (speech && a.onset.size() && a.end.size() && speech->marker(a.onset) &&
        speech->marker(a.end) &&
        speech->marker(a.end)->word_index < speech->marker(a.onset)->word_index)
      error(at(e), "affiliate end '" + a.end + "' stands before its onset '" + a.onset + "'");
    if (!a.focus.empty()) {
      bool found = speech && speech->marker(a.focus);
      if (speech && !found)
        for (const auto& w : speech->words) found = found || sameWord(w, a.focus);
      if (!found)
        error(attrAt(e, "focus"), "affiliate focus '" + a.focus +
                                      "' names neither a time id nor a word of the speech text");
    }
    return a;
  }

  static std::string knownIds(const Speech& s) {
    if (s.markers.empty()) return " (it has none)";
    std::string r = " (known: ";
    for (std::size_t i = 0; i < s.markers.size(); ++i) r += (i ? ", " : "") + s.markers[i].id;
    return r + ")";
  }

  // --- murml-description and BML ------------------------------------------------------------
  Gesture readMurmlDescription(const El& e, const Speech* /*speech*/) {
    Gesture g;
    g.where = at(e);
    const std::string ns = e.node->ns ? str(e.node->ns->href) : std::string();
    if (ns != kMurmlNamespace)
      warning(at(e), "<murml-description> should be in the namespace " +
                         std::string(kMurmlNamespace) +
                         (ns.empty() ? " (it has none)" : " (it is in " + ns + ")"));
    checkAttributes(e, {"scope", "id"});
    g.id = attr(e, "id").value_or("");
    g.scope = attr(e, "scope").value_or("");
    const auto kids = children(e);
    for (const El& c : kids) readConstraintInto(c, g.constraints);
    if (kids.empty()) error(at(e), "<murml-description> is empty; expected a constraint tree");
    return g;
  }

  // --- BML behaviours as MURML forms -----------------------------------------------------
  // Each becomes a Gesture whose constraints are what a MURML author would write for it, so
  // the planner, the checks and the robot's limits treat it as any gesture.
  Constraint staticConstraint(const El& e, const char* attr_name, Slot slot, ValueKind kind,
                              const std::string& text, bool point_to = false) {
    Constraint c;
    c.type = ConstraintType::kStatic;
    c.where = at(e);
    c.slot = slot;
    c.point_to = point_to;
    c.value = readValue(e, attr_name, text, kind);
    return c;
  }

  // A BML target: a point "x y z" (cm, body frame) as written, else a named target, bound as
  // `$name` placeholders are (--bind name=…, a study's places).
  std::string bmlTarget(const El& e) {
    const std::string t = trimmed(required(e, "target", "what to look or point at").value_or(""));
    if (t.empty() || parseValue(ValueKind::kLocation, t).data) return t;
    return "$" + t;
  }

  // BML mode RIGHT_HAND | LEFT_HAND | BOTH_HANDS → a MURML scope.
  std::string bmlHands(const El& e) {
    const std::string m = attr(e, "mode").value_or("RIGHT_HAND");
    if (m == "RIGHT_HAND") return "right_arm";
    if (m == "LEFT_HAND") return "left_arm";
    if (m == "BOTH_HANDS") return "both";
    error(attrAt(e, "mode"), "mode='" + m + "': expected RIGHT_HAND, LEFT_HAND or BOTH_HANDS");
    return "right_arm";
  }

  // <gesture lexeme="…"> (BML core: BEAT, POINT, … or a lexicon's id or function): resolved
  // from the gesture lexicon (lexicon.hpp).
  std::optional<Gesture> bmlGesture(const El& e) {
    checkAttributes(e, {"id", "lexeme", "mode", "target", "amount", "repetition"}, kBmlSyncPoints);
    Gesture g;
    g.lexeme = trimmed(required(e, "lexeme", "the gesture's lexicon entry").value_or(""));
    g.lexeme_where = attrAt(e, "lexeme");
    if (attr(e, "mode")) g.scope = bmlHands(e);
    if (g.lexeme.empty()) return std::nullopt;
    return g;
  }

  // <pointing target="…" mode="…">: the index finger pointed at the target (a deictic).
  std::optional<Gesture> bmlPointing(const El& e) {
    checkAttributes(e, {"id", "target", "mode"}, kBmlSyncPoints);
    Gesture g;
    g.scope = bmlHands(e);
    const std::string target = bmlTarget(e);
    if (target.empty()) return std::nullopt;
    Constraint par;
    par.type = ConstraintType::kParallel;
    par.where = at(e);
    par.children.push_back(
        staticConstraint(e, "mode", Slot::kHandShape, ValueKind::kHandShape, "BSifinger"));
    par.children.push_back(staticConstraint(e, "target", Slot::kExtFingerOrientation,
                                            ValueKind::kLocation, target, true));
    g.constraints.push_back(std::move(par));
    return g;
  }

  // <gaze target="…"> / <gazeShift>: the head turned to the target (the robot has no eyes to
  // move; influence is the head's in any case).
  std::optional<Gesture> bmlGaze(const El& e) {
    checkAttributes(e, {"id", "target", "influence", "offsetAngle", "offsetDirection"},
                    kBmlSyncPoints);
    Gesture g;
    g.scope = "head";
    const std::string target = bmlTarget(e);
    if (target.empty()) return std::nullopt;
    if (const auto inf = attr(e, "influence"))
      if (*inf == "EYES")
        warning(attrAt(e, "influence"),
                "influence EYES: the robot has no eyes to move; the head turns instead");
    g.constraints.push_back(
        staticConstraint(e, "target", Slot::kGazeDirection, ValueKind::kLocation, target, true));
    return g;
  }

  // <head lexeme="NOD|SHAKE" repetition="n" amount="0..1">: a keyframed head movement of the
  // virtual human's neck and skull (as examples/head_nod.murml writes one): per repetition
  // down (or left) and back up (right), 0.35 s a key. amount 0.5 is a 12-degree nod, the
  // moderate one of the example; amount 1 is 24 degrees.
  std::optional<Gesture> bmlHead(const El& e) {
    checkAttributes(e, {"id", "lexeme", "repetition", "amount"}, kBmlSyncPoints);
    const std::string lexeme = required(e, "lexeme", "NOD or SHAKE").value_or("");
    if (lexeme != "NOD" && lexeme != "SHAKE") {
      if (!lexeme.empty())
        warning(attrAt(e, "lexeme"), "head lexeme '" + lexeme +
                                         "': this robot nods (NOD) and shakes (SHAKE) its head "
                                         "only; ignored");
      return std::nullopt;
    }
    double amount = 0.5;
    if (const auto a = numberAttr(e, "amount", false, "a number in [0, 1]")) {
      if (*a < 0.0 || *a > 1.0)
        error(attrAt(e, "amount"), "amount must lie in [0, 1]");
      else
        amount = *a;
    }
    int repetition = 1;
    if (const auto r = numberAttr(e, "repetition", false, "a whole number 1..10")) {
      if (*r < 1 || *r > 10 || *r != static_cast<double>(static_cast<int>(*r)))
        error(attrAt(e, "repetition"), "repetition must be a whole number 1..10");
      else
        repetition = static_cast<int>(*r);
    }
    // Degrees of the whole movement, split 1:2 between the neck (vc4) and the skull as in the
    // example; NOD is the Euler angles' second value (flexion: the face down), SHAKE the third
    // (rotation about the up axis: the face to the left) (host/motor/data/virtual_human.json).
    const double deg = 24.0 * amount;
    const int axis = lexeme == "NOD" ? 1 : 2;
    auto posture = [&](double d) {
      Posture p;
      p.skeleton = "Humanoid";
      for (const auto& [joint, share] : {std::pair{"vc4", 1.0 / 3.0}, {"skullbase", 2.0 / 3.0}}) {
        JointValue j;
        j.joint = joint;
        j.values_deg = {0.0, 0.0, 0.0};
        j.values_deg[static_cast<std::size_t>(axis)] = d * share;
        p.joints.push_back(std::move(j));
      }
      return p;
    };
    Keyframing k;
    k.name = lexeme == "NOD" ? "bmlNod" : "bmlShake";
    k.scope = "neck";
    k.mode = "spline";
    constexpr double kKey_s = 0.35;  // the head's acceleration allows keys this close
    double t = 0.0;
    auto key = [&](double d) {
      Phase ph;
      Frame f;
      f.ftime_s = t;
      f.posture = posture(d);
      f.where = at(e);
      ph.frames.push_back(std::move(f));
      k.phases.push_back(std::move(ph));
      t += kKey_s;
    };
    key(0.0);
    for (int i = 0; i < repetition; ++i) {
      key(lexeme == "NOD" ? deg : -deg);
      key(lexeme == "NOD" ? -deg / 3.0 : deg);
    }
    key(0.0);
    Constraint dyn;
    dyn.type = ConstraintType::kDynamic;
    dyn.where = at(e);
    dyn.keyframing = std::move(k);
    Gesture g;
    g.scope = "head";
    g.constraints.push_back(std::move(dyn));
    return g;
  }

  Utterance readBml(const El& e, std::string& bml_id) {
    Utterance u;
    u.where = at(e);
    checkAttributes(e, {"id", "characterId", "composition"});
    bml_id = required(e, "id", "the BML block's id").value_or("");
    const auto kids = children(e);
    std::set<std::string> behaviour_ids;
    for (const El& c : kids) {
      const std::string n = c.name();
      if (n == "speech") {
        checkAttributes(c, {"id", "start", "end"});
        const std::string id = required(c, "id", "the speech behaviour's id").value_or("");
        bool have_text = false;
        for (const El& t : children(c)) {
          if (t.name() == "text") {
            if (have_text) error(at(t), "a <speech> holds one <text>");
            have_text = true;
            u.speech.push_back(readSpeech(t, id, "sync"));
          } else if (t.name() != "description") {
            unknownElement(t, {"text", "description"});
          }
        }
        if (!have_text) error(at(c), "<speech> lacks <text>");
        behaviour_ids.insert(id);
      } else if (auto id = attr(c, "id")) {
        behaviour_ids.insert(*id);
      }
    }
    struct PendingRef {
      std::size_t gesture;
      std::string sync;
      SourceLocation where;
    };
    std::vector<PendingRef> refs;
    for (const El& c : kids) {
      const std::string n = c.name();
      if (n == "speech") continue;
      std::optional<Gesture> g;
      if (n == "murmlgesture") {
        checkAttributes(c, {"id"}, kBmlSyncPoints);
        for (const El& d : children(c)) {
          if (d.name() == "murml-description") {
            if (g) error(at(d), "a <murmlgesture> holds one <murml-description>");
            g = readMurmlDescription(d, nullptr);
          } else {
            unknownElement(d, {"murml-description"});
          }
        }
        if (!g) {
          error(at(c), "<murmlgesture> lacks <murml-description>");
          continue;
        }
      } else if (n == "gesture") {
        g = bmlGesture(c);
      } else if (n == "head") {
        g = bmlHead(c);
      } else if (n == "gaze" || n == "gazeShift") {
        g = bmlGaze(c);
      } else if (n == "pointing") {
        g = bmlPointing(c);
      } else if (kBehavioursTheRobotLacks.count(n)) {
        warning(at(c),
                "BML behaviour <" + n + ">: " + kBehavioursTheRobotLacks.at(n) + "; ignored");
        continue;
      } else if (kOtherBmlBehaviours.count(n)) {
        warning(at(c), "BML behaviour <" + n + "> is not realised by this robot; ignored");
        continue;
      } else {
        unknownElement(c, {"speech", "murmlgesture", "gesture", "head", "gaze", "pointing"});
        continue;
      }
      if (!g) continue;
      if (u.gestures.size() == limits::kMaxGestures) {
        error(at(c),
              "a BML block holds at most " + std::to_string(limits::kMaxGestures) + " gestures");
        break;
      }
      g->id = required(c, "id", "the behaviour's id").value_or("");
      g->where = at(c);
      for (const char* s : kBmlSyncPoints) {
        const auto v = attr(c, s);
        if (!v) continue;
        const auto ref = readSyncRef(*v);
        if (!ref) {
          error(attrAt(c, s), std::string("sync attribute '") + s + "' = '" + *v +
                                  "': expected seconds or a reference 'id:syncpoint' with an "
                                  "optional '+ s' offset");
          continue;
        }
        if (!timeWithinBounds(*ref, attrAt(c, s), s)) continue;
        g->bml_sync[s] = *ref;
        if (!ref->id.empty()) refs.push_back({u.gestures.size(), ref->id, attrAt(c, s)});
      }
      u.gestures.push_back(std::move(*g));
    }
    // Sync references: "speech:sync" must name a <sync id> of that speech; "behaviour:point"
    // must name a behaviour of this block and a standard sync point.
    static const std::set<std::string> kPoints(kBmlSyncPoints.begin(), kBmlSyncPoints.end());
    for (const auto& r : refs) {
      const std::size_t colon = r.sync.find(':');
      const std::string who = r.sync.substr(0, colon);
      const std::string point = r.sync.substr(colon + 1);
      const Speech* sp = nullptr;
      for (const auto& s : u.speech)
        if (s.id == who) sp = &s;
      if (sp) {
        if (!sp->marker(point) && !kPoints.count(point))
          error(r.where, "'" + r.sync + "': speech '" + who + "' has no <sync id=\"" + point +
                             "\">" + knownIds(*sp));
      } else if (!behaviour_ids.count(who)) {
        error(r.where, "'" + r.sync + "' names no behaviour of this <bml> block");
      } else if (!kPoints.count(point)) {
        error(r.where, "'" + r.sync + "': '" + point +
                           "' is not a BML sync point (start, ready, strokeStart, "
                           "stroke, strokeEnd, relax, end)");
      }
    }
    return u;
  }

  // A time of the file: seconds in [0, limits::kMaxUtterance_s], an offset of at most that.
  bool timeWithinBounds(const TimeRef& t, const SourceLocation& where, const std::string& name) {
    const double lim = limits::kMaxUtterance_s;
    if (t.seconds && (*t.seconds < 0.0 || *t.seconds > lim)) {
      error(where, "'" + name + "' = " + formatNumber(*t.seconds) + " s: expected a time in [0, " +
                       formatNumber(lim) + "] s (an utterance lasts at most 10 minutes)");
      return false;
    }
    if (std::abs(t.offset_s) > lim) {
      error(where, "'" + name + "': offset " + formatNumber(t.offset_s) + " s: expected at most " +
                       formatNumber(lim) + " s either way");
      return false;
    }
    return true;
  }

  static std::optional<TimeRef> readSyncRef(const std::string& text) {
    TimeRef t;
    if (const auto x = parseNumber(text)) {
      t.seconds = *x;
      return t;
    }
    std::string s = trimmed(text);
    // An offset is written after whitespace ("s1:t1 + 0.2"); ids themselves may contain '-'.
    std::size_t op = std::string::npos;
    for (std::size_t i = 1; i < s.size() && op == std::string::npos; ++i)
      if ((s[i] == '+' || s[i] == '-') && isSpace(s[i - 1])) op = i;
    if (op != std::string::npos) {
      const auto off = parseNumber(s.substr(op + 1));
      if (!off) return std::nullopt;
      t.offset_s = s[op] == '-' ? -*off : *off;
      s = trimmed(s.substr(0, op));
    }
    const std::size_t colon = s.find(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == s.size()) return std::nullopt;
    for (char c : s)
      if (isSpace(c)) return std::nullopt;
    t.id = s;
    return t;
  }

  // --- constraint trees ---------------------------------------------------------------------
  void readConstraintInto(const El& e, std::vector<Constraint>& out) {
    if (auto c = readConstraint(e)) out.push_back(std::move(*c));
  }

  std::optional<Constraint> readConstraint(const El& e) {
    const std::string n = e.name();
    Constraint c;
    c.where = at(e);
    if (n == "parallel" || n == "sequence") {
      c.type = n == "parallel" ? ConstraintType::kParallel : ConstraintType::kSequence;
      checkAttributes(e, {"scope", "start", "end", "id"});
      c.scope = attr(e, "scope").value_or("");
      c.start = timeAttr(e, "start");
      c.end = timeAttr(e, "end");
      const auto kids = children(e);
      for (const El& k : kids) readConstraintInto(k, c.children);
      if (kids.empty()) warning(at(e), "empty <" + n + ">");
      return c;
    }
    if (n == "symmetrical") {
      c.type = ConstraintType::kSymmetrical;
      checkAttributes(e, {"scope", "dominant", "symmetry", "center", "centre"});
      c.scope = attr(e, "scope").value_or("");
      if (const auto d = required(e, "dominant", "right_arm or left_arm")) {
        if (*d != "right_arm" && *d != "left_arm")
          error(attrAt(e, "dominant"), "dominant='" + *d + "': expected right_arm or left_arm");
        c.dominant = *d;
      }
      if (const auto s =
              required(e, "symmetry", "Sym, SymMS, SymMT, SymMF or a combination such as SymMST")) {
        if (const auto sym = parseSymmetry(*s))
          c.symmetry = *sym;
        else
          error(attrAt(e, "symmetry"), "symmetry='" + *s +
                                           "': expected Sym, SymMS, SymMT, SymMF or a combination "
                                           "such as SymMST (letters S, T, F once each)");
      }
      const char* cname = attr(e, "center") ? "center" : "centre";
      if (const auto ctr = attr(e, cname)) {
        std::istringstream in(*ctr);
        std::vector<double> v;
        std::string tk;
        bool good = true;
        while (in >> tk) {
          const auto x = parseNumber(tk);
          good = good && x.has_value();
          if (x) v.push_back(*x);
        }
        if (!good || (v.size() != 3 && v.size() != 6)) {
          error(attrAt(e, cname),
                std::string(cname) + "='" + *ctr +
                    "': expected 3 numbers (a point, cm) or 6 (a point and an axis)");
        } else {
          c.center_B_cm = Eigen::Vector3d(v[0], v[1], v[2]);
          if (v.size() == 6) c.center_axis_B = Eigen::Vector3d(v[3], v[4], v[5]);
        }
      }
      const auto kids = children(e);
      for (const El& k : kids) readConstraintInto(k, c.children);
      if (kids.empty())
        error(at(e), "<symmetrical> is empty; expected the dominant arm's constraints");
      return c;
    }
    if (n == "static") {
      c.type = ConstraintType::kStatic;
      checkAttributes(e, {"scope", "slot", "value", "mode", "priority"});
      c.scope = attr(e, "scope").value_or("");
      c.slot = slotAttr(e);
      if (const auto m = attr(e, "mode")) {
        if (*m == "pointTo")
          c.point_to = true;
        else
          error(attrAt(e, "mode"), "mode='" + *m + "': expected \"pointTo\" (or no mode)");
      }
      const auto v = required(e, "value", "the slot's value");
      for (const El& k : children(e)) unknownElement(k, {});
      if (!c.slot || !v) return std::nullopt;
      if (c.point_to && *c.slot != Slot::kExtFingerOrientation && *c.slot != Slot::kGazeDirection &&
          *c.slot != Slot::kPalmOrientation)
        warning(attrAt(e, "mode"), std::string("mode=\"pointTo\" has no meaning for slot ") +
                                       toString(*c.slot) + "; ignored");
      const bool as_location = c.point_to && *c.slot != Slot::kHandShape &&
                               *c.slot != Slot::kHandLocation && *c.slot != Slot::kNeck;
      c.value = readValue(e, "value", *v, as_location ? ValueKind::kLocation : staticKind(*c.slot));
      if (!c.value) return std::nullopt;
      return c;
    }
    if (n == "dynamic") {
      c.type = ConstraintType::kDynamic;
      checkAttributes(e, {"scope", "slot", "priority"});
      c.scope = attr(e, "scope").value_or("");
      const bool has_slot = attr(e, "slot").has_value();
      if (has_slot) c.slot = slotAttr(e);
      const auto kids = children(e);
      for (const El& k : kids) {
        if (k.name() == "dynamicElement") {
          if (!has_slot) {
            error(at(e), "<dynamic> with <dynamicElement>s lacks the required attribute 'slot' (" +
                             std::string(kSlotNames) + ")");
            return std::nullopt;
          }
          if (!c.slot) return std::nullopt;
          if (auto d = readDynamicElement(k, *c.slot)) c.elements.push_back(std::move(*d));
        } else if (k.name() == "keyframing") {
          if (c.keyframing) error(at(k), "a <dynamic> holds one <keyframing>");
          c.keyframing = readKeyframing(k);
        } else {
          unknownElement(k, {"dynamicElement", "keyframing"});
        }
      }
      if (c.keyframing && !c.elements.empty())
        error(at(e), "a <dynamic> holds either <dynamicElement>s or one <keyframing>, not both");
      if (kids.empty())
        error(at(e), "<dynamic> is empty; expected <dynamicElement>s or a <keyframing>");
      return c;
    }
    unknownElement(e, {"parallel", "sequence", "symmetrical", "static", "dynamic"});
    return std::nullopt;
  }

  static constexpr const char* kSlotNames =
      "HandShape, HandLocation, PalmOrientation, ExtFingerOrientation, GazeDirection or Neck";

  std::optional<Slot> slotAttr(const El& e) {
    const auto s = required(e, "slot", kSlotNames);
    if (!s) return std::nullopt;
    static const std::pair<const char*, Slot> kSlots[] = {
        {"HandShape", Slot::kHandShape},
        {"HandLocation", Slot::kHandLocation},
        {"PalmOrientation", Slot::kPalmOrientation},
        {"ExtFingerOrientation", Slot::kExtFingerOrientation},
        {"GazeDirection", Slot::kGazeDirection},
        {"Neck", Slot::kNeck}};
    for (const auto& [name, slot] : kSlots)
      if (*s == name) return slot;
    error(attrAt(e, "slot"), "slot='" + *s + "': expected " + kSlotNames);
    return std::nullopt;
  }

  static ValueKind staticKind(Slot s) {
    switch (s) {
      case Slot::kHandShape:
        return ValueKind::kHandShape;
      case Slot::kHandLocation:
        return ValueKind::kLocation;
      case Slot::kPalmOrientation:
        return ValueKind::kPalmOrientation;
      case Slot::kExtFingerOrientation:
        return ValueKind::kDirection;
      case Slot::kGazeDirection:
        return ValueKind::kDirection;
      case Slot::kNeck:
        return ValueKind::kSymbol;
    }
    return ValueKind::kSymbol;
  }

  std::optional<TimeRef> timeAttr(const El& e, const char* name) {
    const auto v = attr(e, name);
    if (!v) return std::nullopt;
    TimeRef t;
    if (const auto x = parseNumber(*v)) {
      t.seconds = *x;
    } else {
      const std::string s = trimmed(*v);
      if (s.empty()) {
        error(attrAt(e, name), std::string("empty '") + name + "': expected seconds or a time id");
        return std::nullopt;
      }
      t.id = s;
      pending_time_ids_.push_back({s, attrAt(e, name)});
    }
    if (!timeWithinBounds(t, attrAt(e, name), name)) return std::nullopt;
    return t;
  }

  std::optional<Value> readValue(const El& e, const char* attr_name, const std::string& text,
                                 ValueKind kind) {
    const ValueParse p = parseValue(kind, text);
    const SourceLocation where = attrAt(e, attr_name);
    for (const auto& w : p.warnings) warning(where, w);
    if (!p.data) {
      error(where, std::string("bad ") + toString(kind) + " '" + trimmed(text) + "': " + p.error);
      return std::nullopt;
    }
    return Value{kind, trimmed(text), *p.data, where};
  }

  std::optional<DynamicElement> readDynamicElement(const El& e, Slot slot) {
    DynamicElement d;
    d.where = at(e);
    checkAttributes(e, {"scope", "type"});
    d.scope = attr(e, "scope").value_or("");
    if (const auto t = attr(e, "type")) {
      if (*t == "linear")
        d.type = DynamicElementType::kLinear;
      else if (*t == "curve")
        d.type = DynamicElementType::kCurve;
      else if (*t == "chop")
        d.type = DynamicElementType::kChop;
      else if (*t == "via")
        d.type = DynamicElementType::kVia;
      else {
        error(attrAt(e, "type"), "type='" + *t + "': expected linear, curve, chop or via");
        return std::nullopt;
      }
    }
    const auto kids = children(e);
    for (const El& k : kids) {
      if (k.name() != "value") {
        unknownElement(k, {"value"});
        continue;
      }
      checkAttributes(k, {"type", "name", "id"});
      const auto type = required(
          k, "type",
          "start, end, via, direction, distance, normal, shape, extent, roundness or skewedness");
      const auto name = required(k, "name", "the value");
      for (const El& kk : children(k)) unknownElement(kk, {});
      if (!type || !name) continue;
      std::string t = *type == "extension" ? "extent" : *type;
      std::optional<ValueKind> kind;
      if (t == "start" || t == "end" || t == "via") {
        if (slot == Slot::kHandLocation && d.type == DynamicElementType::kChop)
          kind = ValueKind::kDirection;  // a chop swings between two directions of the forearm
        else
          kind = staticKind(slot);
      } else if (t == "direction" || t == "normal") {
        kind = ValueKind::kDirection;
      } else if (t == "distance") {
        kind = ValueKind::kDistance;
      } else if (t == "shape") {
        kind = ValueKind::kCurveShape;
      } else if (t == "extent") {
        kind = ValueKind::kExtent;
      } else if (t == "roundness") {
        kind = ValueKind::kRoundness;
      } else if (t == "skewedness") {
        kind = ValueKind::kSkewedness;
      }
      if (!kind) {
        error(attrAt(k, "type"),
              "value type '" + *type +
                  "': expected start, end, via, direction, distance, normal, shape, extent "
                  "(or extension), roundness or skewedness");
        continue;
      }
      if (t != "via" && d.find(t))
        error(attrAt(k, "type"), "duplicate value of type '" + t + "' in one <dynamicElement>");
      if (auto v = readValue(k, "name", *name, *kind))
        d.values.push_back(DynamicValue{t, std::move(*v)});
    }
    if (kids.empty()) error(at(e), "<dynamicElement> holds no <value>");
    // What a movement of the hand needs to have a path at all (the planner's mapping relies on
    // it: check and plan reject the same files, here, with the element's position).
    if (slot == Slot::kHandLocation && !kids.empty() && !d.find("end")) {
      if (d.type == DynamicElementType::kLinear && (!d.find("direction") || !d.find("distance")))
        error(at(e), "a linear movement needs an end, or a direction and a distance");
      else if (d.type == DynamicElementType::kCurve)
        error(at(e), "a curve needs an end location");
      else if (d.type == DynamicElementType::kVia && !d.find("via"))
        error(at(e), "a via movement needs via points or an end");
    }
    return d;
  }

  Keyframing readKeyframing(const El& e) {
    Keyframing k;
    checkAttributes(e, {"scope", "mode", "easescale", "easeturningpoint", "name", "priority",
                        "insertRestPose", "applyhandconstraint", "id"});
    k.name = attr(e, "name").value_or("");
    k.scope = attr(e, "scope").value_or("");
    k.mode = attr(e, "mode").value_or("linear");
    k.easescale = numberAttr(e, "easescale", false, "a number");
    k.easeturningpoint = numberAttr(e, "easeturningpoint", false, "a number in [0, 1]");
    if (k.easeturningpoint && (*k.easeturningpoint < 0 || *k.easeturningpoint > 1))
      error(attrAt(e, "easeturningpoint"), "easeturningpoint must lie in [0, 1]");
    if (const auto p = numberAttr(e, "priority", false, "an integer")) {
      if (*p != static_cast<double>(static_cast<int>(*p)))
        error(attrAt(e, "priority"), "priority must be an integer");
      else
        k.priority = static_cast<int>(*p);
    }
    std::size_t frames = 0;            // over all phases
    std::optional<double> first_time;  // the first frame's ftime (s)
    bool span_reported = false;
    for (const El& ph : children(e)) {
      if (ph.name() != "phase") {
        unknownElement(ph, {"phase"});
        continue;
      }
      checkAttributes(ph, {"id"});
      Phase phase;
      for (const El& fr : children(ph)) {
        if (fr.name() != "frame") {
          unknownElement(fr, {"frame"});
          continue;
        }
        checkAttributes(fr, {"ftime"});
        Frame f;
        f.where = at(fr);
        auto t = numberAttr(fr, "ftime", true, "the frame's time in seconds");
        if (t && (*t < -limits::kMaxGesture_s || *t > limits::kMaxUtterance_s)) {
          error(attrAt(fr, "ftime"), "ftime " + formatNumber(*t) + " s: expected a time in [" +
                                         formatNumber(-limits::kMaxGesture_s) + ", " +
                                         formatNumber(limits::kMaxUtterance_s) + "] s");
          t.reset();
        }
        if (t) f.ftime_s = *t;
        bool have_posture = false;
        for (const El& po : children(fr)) {
          if (po.name() != "posture") {
            unknownElement(po, {"posture"});
            continue;
          }
          checkAttributes(po, {});
          have_posture = true;
          readPosture(po, f.posture);
        }
        if (!have_posture) error(at(fr), "<frame> lacks <posture>");
        if (!phase.frames.empty() && t && f.ftime_s < phase.frames.back().ftime_s)
          error(attrAt(fr, "ftime"), "frame times must not decrease");
        if (++frames == limits::kMaxKeyframes + 1)
          error(at(fr), "a <keyframing> holds at most " + std::to_string(limits::kMaxKeyframes) +
                            " frames");
        if (t && !first_time) first_time = f.ftime_s;
        if (t && f.ftime_s - first_time.value_or(f.ftime_s) > limits::kMaxGesture_s &&
            !span_reported) {
          span_reported = true;
          error(attrAt(fr, "ftime"), "the keyframing spans " +
                                         formatNumber(f.ftime_s - first_time.value_or(0.0)) +
                                         " s here: a gesture lasts at most " +
                                         formatNumber(limits::kMaxGesture_s) + " s");
        }
        if (frames <= limits::kMaxKeyframes) phase.frames.push_back(std::move(f));
      }
      if (phase.frames.empty()) error(at(ph), "<phase> holds no <frame>");
      k.phases.push_back(std::move(phase));
    }
    if (k.phases.empty()) error(at(e), "<keyframing> holds no <phase>");
    return k;
  }

  // "Humanoid (r_elbow 3 0 53 0)(r_shoulder 3 -1 40 -7) …": an optional skeleton name, then
  // joints as (name nDOF v1 … vn), angles in degrees.
  void readPosture(const El& e, Posture& p) {
    const std::string text = textOf(e);
    std::size_t i = 0;
    auto skip = [&] {
      while (i < text.size() && isSpace(text[i])) ++i;
    };
    skip();
    if (i < text.size() && text[i] != '(') {
      const std::size_t b = i;
      while (i < text.size() && !isSpace(text[i]) && text[i] != '(') ++i;
      p.skeleton = text.substr(b, i - b);
    }
    for (;;) {
      skip();
      if (i >= text.size()) break;
      if (text[i] != '(') {
        error(at(e), "posture: expected '(' to start a joint '(name nDOF v1 ... vn)', got '" +
                         text.substr(i, 20) + "'");
        return;
      }
      const std::size_t close = text.find(')', i);
      if (close == std::string::npos) {
        error(at(e), "posture: unclosed '(' in '" + text.substr(i, 40) + "'");
        return;
      }
      std::istringstream in(text.substr(i + 1, close - i - 1));
      std::vector<std::string> tk;
      std::string s;
      while (in >> s) tk.push_back(s);
      const std::string item = "(" + text.substr(i + 1, close - i - 1) + ")";
      i = close + 1;
      if (tk.size() < 2) {
        error(at(e), "posture: joint " + item + " needs a name and a number of DOF");
        return;
      }
      const auto ndof = parseNumber(tk[1]);
      if (!ndof || *ndof < 1 || *ndof > 6 ||
          *ndof != static_cast<double>(static_cast<int>(*ndof))) {
        error(at(e), "posture: joint " + item + ": expected a DOF count 1..6 after the name");
        return;
      }
      if (tk.size() != static_cast<std::size_t>(*ndof) + 2) {
        error(at(e), "posture: joint " + item + " declares " + tk[1] + " DOF but gives " +
                         std::to_string(tk.size() - 2) + " values");
        return;
      }
      JointValue j;
      j.joint = tk[0];
      for (std::size_t k = 2; k < tk.size(); ++k) {
        const auto x = parseNumber(tk[k]);
        if (!x) {
          error(at(e), "posture: joint " + item + ": '" + tk[k] + "' is not an angle in degrees");
          return;
        }
        j.values_deg.push_back(*x);
      }
      p.joints.push_back(std::move(j));
    }
    if (p.joints.empty()) error(at(e), "<posture> names no joint");
  }

 public:
  // Time ids used by parallel/sequence start/end, checked once the speech is known.
  struct PendingId {
    std::string id;
    SourceLocation where;
  };
  std::vector<PendingId> pending_time_ids_;
  int errors_ = 0;

  void checkTimeIds(const Document& d) {
    for (const auto& p : pending_time_ids_) {
      bool found = false;
      bool any_speech = false;
      for (const auto& u : d.utterances)
        for (const auto& s : u.speech) {
          any_speech = true;
          found = found || s.marker(p.id) ||
                  (p.id.find(':') != std::string::npos && s.id == p.id.substr(0, p.id.find(':')) &&
                   s.marker(p.id.substr(p.id.find(':') + 1)));
        }
      // Without speech (a bare murml-description) ids are bound by the caller's BML block.
      if (any_speech && !found)
        error(p.where, "time '" + p.id + "' names no time marker of the speech");
    }
  }

 private:
  std::string file_;
  ParseOptions options_;
  std::vector<Diagnostic>& diags_;
};

}  // namespace

int ParseResult::errorCount() const {
  return static_cast<int>(
      std::count_if(diagnostics.begin(), diagnostics.end(),
                    [](const Diagnostic& d) { return d.severity == Severity::kError; }));
}
int ParseResult::warningCount() const {
  return static_cast<int>(diagnostics.size()) - errorCount();
}

ParseResult parse(std::string_view xml, std::string_view source_name, const ParseOptions& options) {
  ParseResult result;
  const std::string file(source_name);
  auto fatal = [&](int line, int col, std::string msg) {
    result.diagnostics.push_back(
        Diagnostic{Severity::kError, SourceLocation{file, line, col, ""}, std::move(msg)});
    return result;
  };
  if (xml.size() > options.max_bytes)
    return fatal(1, 1,
                 "input is " + std::to_string(xml.size()) + " bytes; the limit is " +
                     std::to_string(options.max_bytes));
  if (xml.size() > static_cast<std::size_t>(INT32_MAX)) return fatal(1, 1, "input too large");
  if (xml.empty()) return fatal(1, 1, "empty input; expected a MURML document");

  xmlInitParser();
  std::unique_ptr<xmlParserCtxt, XmlCtxtDeleter> ctxt(
      xmlCreateMemoryParserCtxt(xml.data(), static_cast<int>(xml.size())));
  if (!ctxt) return fatal(1, 1, "out of memory creating the XML parser");
  // No network, no DTD loading, no entity substitution, no error printing (we report).
  xmlCtxtUseOptions(ctxt.get(),
                    XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING | XML_PARSE_NOCDATA);
  ctxt->loadsubset = 0;
  ctxt->replaceEntities = 0;
  ctxt->validate = 0;
  SaxState state;
  ctxt->_private = &state;
  ctxt->sax->startElementNs = startElementHook;
  ctxt->sax->serror = structuredErrorHook;
  ctxt->userData = ctxt.get();
  // Refuse external entities and DTDs even if a document asks for them.
  ctxt->sax->externalSubset = nullptr;
  ctxt->sax->resolveEntity = nullptr;

  const int rc = xmlParseDocument(ctxt.get());
  std::unique_ptr<xmlDoc, XmlDocDeleter> doc(ctxt->myDoc);
  ctxt->myDoc = nullptr;
  if (rc != 0 || !ctxt->wellFormed || !doc) {
    int line = 1, col = 1;
    std::string msg = "malformed XML";
    if (state.have_error) {
      line = state.error_line;
      col = state.error_column;
      msg = state.error_message;
    } else if (const xmlError* e = xmlCtxtGetLastError(ctxt.get()); e && e->message) {
      line = e->line;
      col = e->int2;
      msg = e->message;
    }
    return fatal(std::max(1, line), std::max(1, col), "not well-formed XML: " + trimmed(msg));
  }
  Reader reader(file, options, result.diagnostics);
  auto d = reader.read(doc.get());
  if (d) reader.checkTimeIds(*d);
  if (d && reader.errors_ == 0) result.document = std::move(d);
  std::stable_sort(result.diagnostics.begin(), result.diagnostics.end(),
                   [](const Diagnostic& a, const Diagnostic& b) {
                     return a.where.line != b.where.line ? a.where.line < b.where.line
                                                         : a.where.column < b.where.column;
                   });
  return result;
}

ParseResult parseFile(const std::string& path, const ParseOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ParseResult r;
    r.diagnostics.push_back(Diagnostic{Severity::kError, SourceLocation{path, 0, 0, ""},
                                       "cannot open the file for reading"});
    return r;
  }
  in.seekg(0, std::ios::end);
  const auto size = static_cast<std::size_t>(std::max<std::streamoff>(0, in.tellg()));
  if (size > options.max_bytes) {
    ParseResult r;
    r.diagnostics.push_back(Diagnostic{Severity::kError, SourceLocation{path, 1, 1, ""},
                                       "file is " + std::to_string(size) + " bytes; the limit is " +
                                           std::to_string(options.max_bytes)});
    return r;
  }
  in.seekg(0);
  std::string text(size, '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  return parse(text, path, options);
}

}  // namespace coverbal::murml
