#include "host/murml/json_dump.hpp"

#include "shared/util/json.hpp"

namespace coverbal::murml {

namespace {

using json::quote;

std::string num(double x) {
  return formatNumber(x);
}

// Built by appending: GCC 12 warns falsely (-Wrestrict, PR 105329) on "[" + std::string.
std::string vec(const Eigen::Vector3d& v) {
  std::string s(1, '[');
  s += num(v.x());
  s += ", ";
  s += num(v.y());
  s += ", ";
  s += num(v.z());
  s += ']';
  return s;
}

std::string strings(const std::vector<std::string>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + quote(v[i]);
  return s + "]";
}

std::string where(const SourceLocation& l) {
  return "\"line\": " + std::to_string(l.line) + ", \"column\": " + std::to_string(l.column);
}

// Indentation-aware writer of objects and arrays.
class Out {
 public:
  void open(char c) {
    s_ += c;
    ++depth_;
    first_ = true;
  }
  void close(char c) {
    --depth_;
    if (!first_) newline();
    s_ += c;
    first_ = false;
  }
  void key(const std::string& k) {
    item();
    s_ += quote(k) + ": ";
  }
  void item() {
    if (!first_) s_ += ',';
    newline();
    first_ = false;
  }
  void raw(const std::string& r) { s_ += r; }
  void field(const std::string& k, const std::string& raw_value) {
    key(k);
    s_ += raw_value;
  }
  std::string take() { return std::move(s_); }

 private:
  void newline() {
    s_ += '\n';
    s_.append(static_cast<std::size_t>(2 * depth_), ' ');
  }
  std::string s_;
  int depth_ = 0;
  bool first_ = true;
};

struct DataWriter {
  Out& o;
  void operator()(const Placeholder& p) const { o.field("placeholder", quote(p.name)); }
  void operator()(const HandShape& h) const {
    o.field("basic", quote(h.basic));
    std::string m = "[";
    for (std::size_t i = 0; i < h.modifiers.size(); ++i)
      m += (i ? ", " : "") + strings(h.modifiers[i]);
    o.field("modifiers", m + "]");
    std::vector<std::string> f;
    static const char* kNames[] = {"thumb", "index", "middle", "ring", "pinky"};
    for (int i = 0; i < 5; ++i)
      if (h.extended & (1u << i)) f.emplace_back(kNames[i]);
    o.field("extended", strings(f));
    o.field("known", h.known ? "true" : "false");
  }
  void operator()(const Direction& d) const {
    if (!d.symbol.empty()) o.field("symbol", quote(d.symbol));
    o.field("given", vec(d.given_B));
    o.field("unit", vec(d.unit_B));
  }
  void operator()(const PalmOrientation& p) const {
    static const char* kForms[] = {"direction", "roll", "roll-degrees"};
    o.field("form", quote(kForms[static_cast<int>(p.form)]));
    if (!p.symbol.empty()) o.field("symbol", quote(p.symbol));
    o.field("roll_deg", num(p.roll_deg));
    o.field("normal", vec(p.normal.unit_B));
  }
  void operator()(const Location& l) const {
    if (l.form == Location::Form::kVector) {
      o.field("vector_cm", vec(l.p_B_cm));
      return;
    }
    o.field("height", quote(l.height));
    o.field("lateral", quote(l.lateral));
    o.field("distance", quote(l.distance));
    o.field("height_reach", num(l.height_reach));
    o.field("lateral_deg", num(l.lateral_deg));
    o.field("distance_reach", num(l.distance_reach));
  }
  void operator()(const Distance& d) const {
    if (!d.symbol.empty()) o.field("symbol", quote(d.symbol));
    o.field("cm", num(d.cm));
  }
  void operator()(CurveShape s) const { o.field("shape", quote(toString(s))); }
  void operator()(const NamedNumber& n) const {
    if (!n.symbol.empty()) o.field("symbol", quote(n.symbol));
    o.field("value", num(n.value));
  }
  void operator()(const Symbol& s) const { o.field("symbol", quote(s.text)); }
};

void writeValue(Out& o, const Value& v) {
  o.open('{');
  o.field("kind", quote(toString(v.kind)));
  o.field("text", quote(v.text));
  std::visit(DataWriter{o}, v.data);
  o.close('}');
}

void writeTime(Out& o, const std::string& k, const TimeRef& t) {
  std::string r = "{";
  if (t.seconds)
    r += "\"seconds\": " + num(*t.seconds);
  else
    r += "\"id\": " + quote(t.id);
  if (t.offset_s != 0.0) r += ", \"offset_s\": " + num(t.offset_s);
  o.field(k, r + "}");
}

void writeConstraint(Out& o, const Constraint& c) {
  o.open('{');
  o.field("type", quote(toString(c.type)));
  o.raw(", " + where(c.where));
  if (!c.scope.empty()) o.field("scope", quote(c.scope));
  if (c.start) writeTime(o, "start", *c.start);
  if (c.end) writeTime(o, "end", *c.end);
  if (c.type == ConstraintType::kSymmetrical) {
    o.field("dominant", quote(c.dominant));
    o.field("symmetry", quote(format(c.symmetry)));
    if (c.center_B_cm) o.field("center_cm", vec(*c.center_B_cm));
    if (c.center_axis_B) o.field("center_axis", vec(*c.center_axis_B));
  }
  if (c.slot) o.field("slot", quote(toString(*c.slot)));
  if (c.point_to) o.field("mode", quote("pointTo"));
  if (c.value) {
    o.key("value");
    writeValue(o, *c.value);
  }
  if (!c.elements.empty()) {
    o.key("elements");
    o.open('[');
    for (const auto& e : c.elements) {
      o.item();
      o.open('{');
      o.field("type", quote(toString(e.type)));
      o.raw(", " + where(e.where));
      if (!e.scope.empty()) o.field("scope", quote(e.scope));
      o.key("values");
      o.open('{');
      for (const auto& dv : e.values) {
        o.key(dv.type);
        writeValue(o, dv.value);
      }
      o.close('}');
      o.close('}');
    }
    o.close(']');
  }
  if (c.keyframing) {
    const Keyframing& k = *c.keyframing;
    o.key("keyframing");
    o.open('{');
    o.field("name", quote(k.name));
    o.field("mode", quote(k.mode));
    if (!k.scope.empty()) o.field("scope", quote(k.scope));
    if (k.easescale) o.field("easescale", num(*k.easescale));
    if (k.easeturningpoint) o.field("easeturningpoint", num(*k.easeturningpoint));
    if (k.priority) o.field("priority", std::to_string(*k.priority));
    o.key("phases");
    o.open('[');
    for (const auto& ph : k.phases) {
      o.item();
      o.open('[');
      for (const auto& f : ph.frames) {
        o.item();
        o.open('{');
        o.field("ftime_s", num(f.ftime_s));
        o.field("skeleton", quote(f.posture.skeleton));
        o.key("joints");
        o.open('{');
        for (const auto& j : f.posture.joints) {
          std::string a = "[";
          for (std::size_t i = 0; i < j.values_deg.size(); ++i)
            a += (i ? ", " : "") + num(j.values_deg[i]);
          o.field(j.joint, a + "]");
        }
        o.close('}');
        o.close('}');
      }
      o.close(']');
    }
    o.close(']');
    o.close('}');
  }
  if (!c.children.empty()) {
    o.key("children");
    o.open('[');
    for (const auto& k : c.children) {
      o.item();
      writeConstraint(o, k);
    }
    o.close(']');
  }
  o.close('}');
}

void writeSpeech(Out& o, const Speech& s) {
  o.open('{');
  if (!s.id.empty()) o.field("id", quote(s.id));
  if (!s.lang.empty()) o.field("lang", quote(s.lang));
  o.field("text", quote(s.text));
  o.field("words", strings(s.words));
  o.key("markers");
  o.open('[');
  for (const auto& m : s.markers) {
    o.item();
    o.raw("{\"id\": " + quote(m.id) + ", \"offset\": " + std::to_string(m.offset) +
          ", \"word_index\": " + std::to_string(m.word_index) +
          ", \"chunkborder\": " + (m.chunkborder ? "true" : "false") + "}");
  }
  o.close(']');
  o.close('}');
}

void writeGesture(Out& o, const Gesture& g) {
  o.open('{');
  o.field("id", quote(g.id));
  o.raw(", " + where(g.where));
  if (!g.scope.empty()) o.field("scope", quote(g.scope));
  if (!g.behaviorspec_id.empty()) o.field("behaviorspec", quote(g.behaviorspec_id));
  if (!g.lexeme.empty()) o.field("lexeme", quote(g.lexeme));
  if (g.affiliate)
    o.field("affiliate", "{\"onset\": " + quote(g.affiliate->onset) +
                             ", \"end\": " + quote(g.affiliate->end) +
                             ", \"focus\": " + quote(g.affiliate->focus) + "}");
  if (g.timing)
    o.field("timing", "{\"onset_s\": " + num(g.timing->onset_s) +
                          ", \"end_s\": " + num(g.timing->end_s) + "}");
  if (!g.bml_sync.empty()) {
    o.key("sync");
    o.open('{');
    for (const auto& [k, t] : g.bml_sync) writeTime(o, k, t);
    o.close('}');
  }
  if (!g.function.empty()) {
    o.key("function");
    o.open('{');
    for (const auto& [k, v] : g.function) o.field(k, quote(v));
    o.close('}');
  }
  o.key("constraints");
  o.open('[');
  for (const auto& c : g.constraints) {
    o.item();
    writeConstraint(o, c);
  }
  o.close(']');
  o.close('}');
}

}  // namespace

std::string toJson(const Value& v) {
  Out o;
  writeValue(o, v);
  return o.take();
}

std::string toJson(const Document& doc, const std::vector<Diagnostic>& diagnostics) {
  Out o;
  o.open('{');
  o.field("file", quote(doc.file));
  o.field("dialect", quote(toString(doc.dialect)));
  if (!doc.bml_id.empty()) o.field("bml_id", quote(doc.bml_id));
  o.key("utterances");
  o.open('[');
  for (const auto& u : doc.utterances) {
    o.item();
    o.open('{');
    o.key("speech");
    o.open('[');
    for (const auto& s : u.speech) {
      o.item();
      writeSpeech(o, s);
    }
    o.close(']');
    o.key("gestures");
    o.open('[');
    for (const auto& g : u.gestures) {
      o.item();
      writeGesture(o, g);
    }
    o.close(']');
    o.close('}');
  }
  o.close(']');
  if (doc.dialect == Dialect::kLexicon) {
    o.key("lexicon");
    o.open('[');
    for (const auto& g : doc.lexicon) {
      o.item();
      writeGesture(o, g);
    }
    o.close(']');
  }
  o.key("diagnostics");
  o.open('[');
  for (const auto& d : diagnostics) {
    o.item();
    o.raw(std::string("{\"severity\": ") +
          (d.severity == Severity::kError ? "\"error\"" : "\"warning\"") + ", " + where(d.where) +
          ", \"path\": " + quote(d.where.path) + ", \"message\": " + quote(d.message) + "}");
  }
  o.close(']');
  o.close('}');
  return o.take() + "\n";
}

}  // namespace coverbal::murml
