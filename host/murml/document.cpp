#include "host/murml/document.hpp"

#include <sstream>

namespace coverbal::murml {

std::string Diagnostic::str() const {
  std::string s = where.file + ":" + std::to_string(where.line) + ":" +
                  std::to_string(where.column) + ": " +
                  (severity == Severity::kError ? "error: " : "warning: ") + message;
  if (!where.path.empty()) s += " [" + where.path + "]";
  return s;
}

const char* toString(Dialect d) {
  switch (d) {
    case Dialect::kAceUtterance:
      return "ace-utterance";
    case Dialect::kMurmlDescription:
      return "murml-description";
    case Dialect::kBml:
      return "bml";
    case Dialect::kLexicon:
      return "lexicon";
  }
  return "?";
}

const char* toString(Slot s) {
  switch (s) {
    case Slot::kHandShape:
      return "HandShape";
    case Slot::kHandLocation:
      return "HandLocation";
    case Slot::kPalmOrientation:
      return "PalmOrientation";
    case Slot::kExtFingerOrientation:
      return "ExtFingerOrientation";
    case Slot::kGazeDirection:
      return "GazeDirection";
    case Slot::kNeck:
      return "Neck";
  }
  return "?";
}

const char* toString(DynamicElementType t) {
  switch (t) {
    case DynamicElementType::kLinear:
      return "linear";
    case DynamicElementType::kCurve:
      return "curve";
    case DynamicElementType::kChop:
      return "chop";
    case DynamicElementType::kVia:
      return "via";
  }
  return "?";
}

const char* toString(ConstraintType t) {
  switch (t) {
    case ConstraintType::kParallel:
      return "parallel";
    case ConstraintType::kSequence:
      return "sequence";
    case ConstraintType::kSymmetrical:
      return "symmetrical";
    case ConstraintType::kStatic:
      return "static";
    case ConstraintType::kDynamic:
      return "dynamic";
  }
  return "?";
}

const TimeMarker* Speech::marker(std::string_view id) const {
  for (const auto& m : markers)
    if (m.id == id) return &m;
  return nullptr;
}

const Value* DynamicElement::find(std::string_view type) const {
  for (const auto& v : values)
    if (v.type == type) return &v.value;
  return nullptr;
}

std::optional<Symmetry> parseSymmetry(std::string_view text) {
  std::istringstream in{std::string(text)};
  std::string word;
  Symmetry s;
  bool any = false;
  while (in >> word) {
    any = true;
    if (word == "Sym") continue;
    if (word.rfind("SymM", 0) != 0 || word.size() == 4) return std::nullopt;
    for (std::size_t i = 4; i < word.size(); ++i) {
      bool* flag = nullptr;
      switch (word[i]) {
        case 'S':
          flag = &s.mirror_sagittal;
          break;
        case 'T':
          flag = &s.mirror_transversal;
          break;
        case 'F':
          flag = &s.mirror_frontal;
          break;
        default:
          return std::nullopt;
      }
      if (*flag) return std::nullopt;  // a letter twice ("SymMSS", "SymMS SymMS")
      *flag = true;
    }
  }
  if (!any) return std::nullopt;
  return s;
}

std::string format(const Symmetry& s) {
  if (!s.mirror_sagittal && !s.mirror_transversal && !s.mirror_frontal) return "Sym";
  std::string r = "SymM";
  if (s.mirror_sagittal) r += 'S';
  if (s.mirror_transversal) r += 'T';
  if (s.mirror_frontal) r += 'F';
  return r;
}

namespace {

void bindValue(Value& v, const std::map<std::string, std::string>& bindings,
               std::vector<Diagnostic>& out) {
  const auto* p = std::get_if<Placeholder>(&v.data);
  if (!p) return;
  const auto it = bindings.find(p->name);
  if (it == bindings.end()) {
    // An example of the kind the slot reads, so the user sees what a binding looks like.
    const char* example = v.kind == ValueKind::kDirection         ? "DirR"
                          : v.kind == ValueKind::kPalmOrientation ? "PalmD"
                          : v.kind == ValueKind::kLocation  ? "LocShoulder LocCCenterRight LocFar"
                          : v.kind == ValueKind::kHandShape ? "BSfist"
                                                            : "VALUE";
    out.push_back({Severity::kError, v.where,
                   "placeholder '$" + p->name + "' is not bound: give it a " + toString(v.kind) +
                       " value with --bind " + p->name + "=VALUE (e.g. --bind '" + p->name + "=" +
                       example + "')"});
    return;
  }
  const ValueParse r = parseValue(v.kind, it->second);
  for (const auto& w : r.warnings)
    out.push_back({Severity::kWarning, v.where, "$" + p->name + ": " + w});
  if (!r.data || std::holds_alternative<Placeholder>(*r.data)) {
    out.push_back({Severity::kError, v.where,
                   "binding of '$" + p->name + "' = '" + it->second + "' is not a " +
                       toString(v.kind) +
                       (r.data ? " (a placeholder cannot bind another)" : ": " + r.error)});
    return;
  }
  v.data = *r.data;
  v.text = it->second;
}

void bindTree(Constraint& c, const std::map<std::string, std::string>& b,
              std::vector<Diagnostic>& out) {
  if (c.value) bindValue(*c.value, b, out);
  for (auto& e : c.elements)
    for (auto& dv : e.values) bindValue(dv.value, b, out);
  for (auto& k : c.children) bindTree(k, b, out);
}

}  // namespace

std::vector<Diagnostic> bind(Document& doc, const std::map<std::string, std::string>& bindings) {
  std::vector<Diagnostic> out;
  for (auto& u : doc.utterances)
    for (auto& g : u.gestures)
      for (auto& c : g.constraints) bindTree(c, bindings, out);
  return out;
}

}  // namespace coverbal::murml
