#include "host/murml/lexicon.hpp"

#include <algorithm>
#include <filesystem>
#include <set>

#include "host/murml/parser.hpp"

namespace coverbal::murml {

namespace {

std::string position(const SourceLocation& w) {
  return w.file + ":" + std::to_string(w.line);
}

const Gesture* findEntry(const std::vector<Lexicon>& lexicons, const std::string& name,
                         bool by_function) {
  for (const Lexicon& l : lexicons)
    for (const Gesture& e : l.entries) {
      if (!by_function && e.id == name) return &e;
      const auto f = e.function.find("name");
      if (by_function && f != e.function.end() && f->second == name) return &e;
    }
  return nullptr;
}

// "a, b, c" of the entries' ids and functions, at most a dozen, for the error.
std::string known(const std::vector<Lexicon>& lexicons) {
  std::vector<std::string> names;
  for (const Lexicon& l : lexicons)
    for (const Gesture& e : l.entries) {
      names.push_back(e.id);
      const auto f = e.function.find("name");
      if (f != e.function.end()) names.push_back("function " + f->second);
    }
  std::string out;
  for (std::size_t i = 0; i < names.size() && i < 12; ++i) out += (i ? ", " : "") + names[i];
  if (names.size() > 12) out += ", …";
  return out;
}

}  // namespace

bool scopeTheRobotLacks(const std::string& scope) {
  static const std::set<std::string> kLacks = {"face",     "mouth",   "lips",      "eyes",
                                               "eyebrows", "eyelids", "legs",      "leg",
                                               "feet",     "foot",    "locomotion"};
  return kLacks.count(scope) > 0;
}

LexiconResult loadLexicon(const std::string& path) {
  ParseResult r = parseFile(path);
  LexiconResult out;
  out.diagnostics = std::move(r.diagnostics);
  if (!r.document) return out;
  if (r.document->dialect != Dialect::kLexicon) {
    out.diagnostics.push_back(
        {Severity::kError, SourceLocation{path, 1, 1, ""},
         std::string("not a gesture lexicon: the root element is that of ") +
             (r.document->dialect == Dialect::kBml ? "a BML block" : "a MURML utterance") +
             " (a lexicon's root is <gestures>)"});
    return out;
  }
  out.lexicon = Lexicon{path, std::move(r.document->lexicon)};
  return out;
}

std::vector<Lexicon> loadLexicons(const std::vector<std::string>& paths,
                                  std::vector<Diagnostic>& diagnostics) {
  std::vector<Lexicon> out;
  std::set<std::string> seen;
  for (const std::string& p : paths) {
    std::error_code ec;
    const std::string key = std::filesystem::weakly_canonical(p, ec).string();
    if (!seen.insert(ec ? p : key).second) continue;
    LexiconResult r = loadLexicon(p);
    diagnostics.insert(diagnostics.end(), r.diagnostics.begin(), r.diagnostics.end());
    if (r.lexicon) out.push_back(std::move(*r.lexicon));
  }
  return out;
}

std::vector<std::string> lexiconsBeside(const std::string& utterance_path) {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  std::error_code ec;
  const fs::path dir = fs::path(utterance_path).parent_path();
  for (const auto& e : fs::directory_iterator(dir.empty() ? fs::path(".") : dir, ec)) {
    const std::string name = e.path().filename().string();
    const std::string suffix = ".lexicon.xml";
    const bool by_name = name == "lexicon.xml" ||
                         (name.size() > suffix.size() &&
                          name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0);
    if (by_name && e.is_regular_file(ec)) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<Diagnostic> resolveLexicon(Document& doc, const std::vector<Lexicon>& lexicons) {
  std::vector<Diagnostic> out;
  for (Utterance& u : doc.utterances) {
    std::vector<Gesture> kept;
    for (Gesture& g : u.gestures) {
      if (g.lexeme.empty()) {
        kept.push_back(std::move(g));
        continue;
      }
      const SourceLocation& at = g.lexeme_where.file.empty() ? g.where : g.lexeme_where;
      if (lexicons.empty()) {
        out.push_back({Severity::kError, at,
                       "gesture '" + g.id + "' names the lexicon entry '" + g.lexeme +
                           "', and no lexicon is loaded (--lexicon FILE, or a lexicon.xml or "
                           "*.lexicon.xml beside the utterance)"});
        continue;
      }
      const Gesture* e = findEntry(lexicons, g.lexeme, false);
      if (!e) e = findEntry(lexicons, g.lexeme, true);
      if (!e) {
        std::string files;
        for (const Lexicon& l : lexicons) files += (files.empty() ? "" : ", ") + l.file;
        out.push_back({Severity::kError, at,
                       "gesture '" + g.id + "': no lexicon entry has the id or function '" +
                           g.lexeme + "' (in " + files + ": " + known(lexicons) + ")"});
        continue;
      }
      const std::string scope = g.scope.empty() ? e->scope : g.scope;
      if (scopeTheRobotLacks(scope)) {
        out.push_back({Severity::kWarning, at,
                       "gesture '" + g.id + "': lexicon entry '" + e->id + "' (" +
                           position(e->where) + ") is of scope '" + scope +
                           "', which this robot lacks; the gesture is not performed"});
        continue;
      }
      g.scope = scope;
      g.constraints = e->constraints;
      if (g.function.empty()) g.function = e->function;
      kept.push_back(std::move(g));
    }
    u.gestures = std::move(kept);
  }
  return out;
}

std::vector<Diagnostic> resolveLexiconFor(Document& doc, const std::string& utterance_path,
                                          const std::vector<std::string>& lexicon_files) {
  bool refers = false;
  for (const Utterance& u : doc.utterances)
    for (const Gesture& g : u.gestures) refers |= !g.lexeme.empty();
  if (!refers) return {};
  std::vector<std::string> files = lexicon_files;
  for (auto& f : lexiconsBeside(utterance_path)) files.push_back(std::move(f));
  std::vector<Diagnostic> out;
  const std::vector<Lexicon> lexicons = loadLexicons(files, out);
  for (auto& d : resolveLexicon(doc, lexicons)) out.push_back(std::move(d));
  return out;
}

}  // namespace coverbal::murml
