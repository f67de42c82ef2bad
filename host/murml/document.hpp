// A parsed MURML document: utterances (speech text with time markers) and gestures with their
// timing and constraint trees of typed form values. Produced by parser.hpp, read by the planner.
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "host/murml/values.hpp"

namespace coverbal::murml {

// Where something stood in its file (1-based line and column of the element's '<' or of the
// attribute's name) and its element path ("/definition/utterance/behaviorspec[2]/gesture").
struct SourceLocation {
  std::string file;
  int line = 0;
  int column = 0;
  std::string path;
};

enum class Severity { kError, kWarning };

struct Diagnostic {
  Severity severity = Severity::kError;
  SourceLocation where;
  std::string message;
  // "file:line:col: error: message [/element/path]"
  std::string str() const;
};

// kLexicon: Max's gesture lexicon (root <gestures>, one <gesture id scope> per entry with its
// <function name>s and <constraints>), referred to by utterances (lexicon.hpp).
enum class Dialect { kAceUtterance, kMurmlDescription, kBml, kLexicon };
const char* toString(Dialect d);

// A <time id/> marker (ACE) or <sync id/> (BML) in the speech text.
struct TimeMarker {
  std::string id;
  std::size_t offset = 0;      // byte offset into Speech::text where the marker stands
  std::size_t word_index = 0;  // index into Speech::words of the first word after the marker
  bool chunkborder = false;
  SourceLocation where;
};

struct Speech {
  std::string id;                  // BML speech id; empty for ACE
  std::string text;                // whitespace collapsed to single spaces, trimmed
  std::vector<std::string> words;  // words of text, punctuation stripped
  std::vector<TimeMarker> markers;
  // The xml:lang in force at the speech (its own, else its <utterance>'s, <bml>'s, …: XML's
  // inheritance), e.g. "de-DE"; empty where the file gives none.
  std::string lang;
  SourceLocation where;
  const TimeMarker* marker(std::string_view id) const;
};

enum class Slot {
  kHandShape,
  kHandLocation,
  kPalmOrientation,
  kExtFingerOrientation,
  kGazeDirection,
  kNeck
};
const char* toString(Slot s);

// A value as written plus what it was read as.
struct Value {
  ValueKind kind = ValueKind::kSymbol;
  std::string text;  // as written (whitespace trimmed)
  ValueData data;
  SourceLocation where;
};

struct Symmetry {
  bool mirror_sagittal = false;     // S: left-right
  bool mirror_transversal = false;  // T: up-down
  bool mirror_frontal = false;      // F: front-back
  bool operator==(const Symmetry&) const = default;
};
// "Sym", "SymMS", "SymMST", … (letters S, T, F once each, any order; combinations may also be
// written as several words "SymMS SymMT"). nullopt when unparseable.
std::optional<Symmetry> parseSymmetry(std::string_view text);
std::string format(const Symmetry& s);  // canonical: "Sym" or "SymM" + S?T?F?

// A reference to a point in time: seconds, or a time/sync id (ACE: a <time> id; BML:
// "speech:sync" or "behaviour:syncpoint").
struct TimeRef {
  std::optional<double> seconds;  // absolute time, s
  std::string id;                 // reference; empty when `seconds` is set
  double offset_s = 0.0;          // BML "s1:t1 + 0.5"
};

// `value` elements of a dynamicElement, by their `type`.
struct DynamicValue {
  std::string type;  // canonical: start, end, via, direction, distance, normal, shape, extent,
                     // roundness, skewedness ("extension" is read as extent)
  Value value;
};

enum class DynamicElementType { kLinear, kCurve, kChop, kVia };
const char* toString(DynamicElementType t);

struct DynamicElement {
  DynamicElementType type = DynamicElementType::kLinear;
  std::string scope;
  std::vector<DynamicValue> values;
  SourceLocation where;
  const Value* find(std::string_view type) const;  // first value of that type or nullptr
};

// One joint of a posture: (name nDOF v1 … vn), angles in degrees as written.
struct JointValue {
  std::string joint;
  std::vector<double> values_deg;
};

struct Posture {
  std::string skeleton;  // leading name ("Humanoid"); may be empty
  std::vector<JointValue> joints;
};

struct Frame {
  double ftime_s = 0.0;
  Posture posture;
  SourceLocation where;
};

struct Phase {
  std::vector<Frame> frames;
};

struct Keyframing {
  std::string name;
  std::string scope;
  std::string mode;  // interpolation: "spline", "linear", … (as written; default "linear")
  std::optional<double> easescale;
  std::optional<double> easeturningpoint;
  std::optional<int> priority;
  std::vector<Phase> phases;
};

enum class ConstraintType { kParallel, kSequence, kSymmetrical, kStatic, kDynamic };
const char* toString(ConstraintType t);

struct Constraint {
  ConstraintType type = ConstraintType::kParallel;
  SourceLocation where;
  std::string scope;  // as written; empty when inherited
  // parallel / sequence / symmetrical
  std::vector<Constraint> children;
  std::optional<TimeRef> start, end;  // optional parallel/sequence timing
  // symmetrical
  std::string dominant;  // "right_arm" or "left_arm"
  Symmetry symmetry;
  std::optional<Eigen::Vector3d> center_B_cm;    // symmetry centre point
  std::optional<Eigen::Vector3d> center_axis_B;  // optional second triple of `center`
  // static / dynamic
  std::optional<Slot> slot;    // dynamic holding keyframing has none
  bool point_to = false;       // static mode="pointTo": the value is a location to point at
  std::optional<Value> value;  // static
  std::vector<DynamicElement> elements;  // dynamic
  std::optional<Keyframing> keyframing;  // dynamic
};

// ACE <affiliate onset end focus>: time ids in the speech; focus may also name a word.
struct Affiliate {
  std::string onset;
  std::string end;
  std::string focus;
};

struct AbsoluteTiming {
  double onset_s = 0.0;
  double end_s = 0.0;
};

struct Gesture {
  std::string id;
  std::string scope;
  std::string behaviorspec_id;  // ACE <behaviorspec id>
  std::optional<Affiliate> affiliate;
  std::optional<AbsoluteTiming> timing;
  std::map<std::string, TimeRef> bml_sync;      // BML murmlgesture: start, stroke, end, … refs
  std::map<std::string, std::string> function;  // ACE <function> attributes (+ "text")
  // A reference into a gesture lexicon instead of constraints of its own: an entry's id or
  // communicative function (ACE <gesture lexeme="…"> or <gesture function="…">, BML <gesture
  // lexeme="…">); resolved by resolveLexicon (lexicon.hpp), which fills `constraints`.
  std::string lexeme;
  SourceLocation lexeme_where;
  std::vector<Constraint> constraints;
  SourceLocation where;
};

struct Utterance {
  std::vector<Speech> speech;
  std::vector<Gesture> gestures;
  SourceLocation where;
};

struct Document {
  Dialect dialect = Dialect::kAceUtterance;
  std::string file;
  std::string bml_id;
  std::vector<Utterance> utterances;
  std::vector<Gesture> lexicon;  // kLexicon: the entries, in file order
};

// Binds `$name` placeholders to value texts ("refloc" -> "LocShoulder LocRight LocFar") and
// re-reads them as the kind their slot expects. Unbound placeholders stay and are reported as
// errors; a binding that does not parse is an error naming the placeholder's location.
std::vector<Diagnostic> bind(Document& doc, const std::map<std::string, std::string>& bindings);

}  // namespace coverbal::murml
