#include "host/murml/values.hpp"
#include "host/murml/limits.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace coverbal::murml {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Symbol tables. Heights and distances are in units of arm reach so that task_space.hpp can
// scale them to any body; the proportions are those of an adult human (shoulder to hip about
// 0.75 reach, head top about 0.45 reach above the shoulders).
struct NamedValue {
  const char* name;
  double value;
};

constexpr std::array kHeights{
    NamedValue{"LocAboveHead", 0.60}, NamedValue{"LocHead", 0.40},
    NamedValue{"LocForehead", 0.42},  NamedValue{"LocEyes", 0.36},
    NamedValue{"LocNose", 0.32},      NamedValue{"LocMouth", 0.28},
    NamedValue{"LocChin", 0.24},      NamedValue{"LocNeck", 0.14},
    NamedValue{"LocShoulder", 0.0},   NamedValue{"LocUpperChest", -0.12},
    NamedValue{"LocChest", -0.22},    NamedValue{"LocLowerChest", -0.32},
    NamedValue{"LocStomach", -0.45},  NamedValue{"LocAbdomen", -0.55},
    NamedValue{"LocBelt", -0.62},     NamedValue{"LocHip", -0.72},
    NamedValue{"LocBelowHip", -0.90},
};
// Lateral angle from straight ahead, degrees, positive to the speaker's left.
constexpr std::array kLaterals{
    NamedValue{"LocPeripheryLeft", 90.0},   NamedValue{"LocLeft", 60.0},
    NamedValue{"LocCenterLeft", 35.0},      NamedValue{"LocCCenterLeft", 15.0},
    NamedValue{"LocCCenter", 0.0},          NamedValue{"LocCCenterRight", -15.0},
    NamedValue{"LocCenterRight", -35.0},    NamedValue{"LocRight", -60.0},
    NamedValue{"LocPeripheryRight", -90.0},
};
// Radius from the body's mid-line, arm reach.
constexpr std::array kDistances{
    NamedValue{"LocContact", 0.25}, NamedValue{"LocNear", 0.40}, NamedValue{"LocNorm", 0.60},
    NamedValue{"LocFar", 0.80},     NamedValue{"LocFFar", 0.90}, NamedValue{"LocStretched", 1.00},
};
// Spellings of real files mapped onto the canonical symbols.
struct Alias {
  const char* spelled;
  const char* canonical;
};
constexpr std::array kLocationAliases{
    Alias{"LocStreched", "LocStretched"},
    Alias{"LocCenter", "LocCCenter"},
    Alias{"LocClose", "LocNear"},
};

// Movement distances, cm of the virtual human.
constexpr std::array kMoveDistances{
    NamedValue{"DistContact", 2.0}, NamedValue{"DistSmall", 10.0}, NamedValue{"DistShort", 10.0},
    NamedValue{"DistNorm", 20.0},   NamedValue{"DistLarge", 35.0}, NamedValue{"DistLong", 35.0},
    NamedValue{"DistFar", 50.0},
};
constexpr double kDefaultMoveDistanceCm = 20.0;

constexpr std::array kExtents{NamedValue{"Flat", 0.25}, NamedValue{"Normal", 0.5},
                              NamedValue{"Large", 0.75}};
constexpr std::array kRoundness{NamedValue{"Sharp", 0.9}, NamedValue{"Normal", 0.0},
                                NamedValue{"Broad", -0.9}};
constexpr std::array kSkewedness{NamedValue{"Round", 0.0}, NamedValue{"FunnelS", -0.8},
                                 NamedValue{"FunnelE", 0.8}};

struct ShapeEntry {
  const char* name;
  std::uint8_t extended;
};
constexpr std::uint8_t kAllFingers = kIndex | kMiddle | kRing | kPinky;
// Basic hand shapes: HamNoSys-style BS… and the ASL alphabet shapes ACE uses, with the fingers
// each extends (curved but spread fingers, as in C shapes, count as extended: the hand is open).
constexpr std::array kShapes{
    ShapeEntry{"BSflat", kAllFingers},
    ShapeEntry{"BSneutral", kAllFingers},
    ShapeEntry{"BSfist", 0},
    ShapeEntry{"BSifinger", kIndex},
    ShapeEntry{"BSfinger2", kIndex},
    ShapeEntry{"BSfinger23", kIndex | kMiddle},
    ShapeEntry{"BSfinger23spread", kIndex | kMiddle},
    ShapeEntry{"BSfinger2345", kAllFingers},
    ShapeEntry{"BSpinch12", 0},
    ShapeEntry{"BSpinchall", 0},
    ShapeEntry{"BSpinch12open", kMiddle | kRing | kPinky},
    ShapeEntry{"BScee12", kIndex | kThumb},
    ShapeEntry{"BSceeall", kAllFingers},
    ShapeEntry{"BScee12open", kAllFingers},
    ShapeEntry{"BScup", kAllFingers},
    ShapeEntry{"BSthumb", kThumb},
    ShapeEntry{"ASLa", kThumb},
    ShapeEntry{"ASLb", kAllFingers},
    ShapeEntry{"ASLc", kAllFingers | kThumb},
    ShapeEntry{"ASLclarge", kAllFingers | kThumb},
    ShapeEntry{"ASLd", kIndex},
    ShapeEntry{"ASLe", 0},
    ShapeEntry{"ASLf", kMiddle | kRing | kPinky},
    ShapeEntry{"ASLg", kIndex | kThumb},
    ShapeEntry{"ASLh", kIndex | kMiddle},
    ShapeEntry{"ASLi", kPinky},
    ShapeEntry{"ASLk", kIndex | kMiddle | kThumb},
    ShapeEntry{"ASLl", kIndex | kThumb},
    ShapeEntry{"ASLm", 0},
    ShapeEntry{"ASLn", 0},
    ShapeEntry{"ASLo", 0},
    ShapeEntry{"ASLp", kIndex | kMiddle | kThumb},
    ShapeEntry{"ASLq", kIndex | kThumb},
    ShapeEntry{"ASLr", kIndex | kMiddle},
    ShapeEntry{"ASLs", 0},
    ShapeEntry{"ASLt", 0},
    ShapeEntry{"ASLu", kIndex | kMiddle},
    ShapeEntry{"ASLv", kIndex | kMiddle},
    ShapeEntry{"ASLw", kIndex | kMiddle | kRing},
    ShapeEntry{"ASLx", kIndex},
    ShapeEntry{"ASLy", kThumb | kPinky},
    ShapeEntry{"ASL1", kIndex},
    ShapeEntry{"ASL3", kIndex | kMiddle | kThumb},
    ShapeEntry{"ASL5", kAllFingers | kThumb},
};

template <std::size_t N>
const NamedValue* lookup(const std::array<NamedValue, N>& table, std::string_view name) {
  for (const auto& e : table)
    if (name == e.name) return &e;
  return nullptr;
}

template <std::size_t N>
std::string names(const std::array<NamedValue, N>& table) {
  std::string s;
  for (const auto& e : table) {
    if (!s.empty()) s += ", ";
    s += e.name;
  }
  return s;
}

bool isSpace(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && isSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && isSpace(s.back())) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> splitWs(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && isSpace(s[i])) ++i;
    const std::size_t b = i;
    while (i < s.size() && !isSpace(s[i])) ++i;
    if (i > b) out.push_back(s.substr(b, i - b));
  }
  return out;
}

// Built by appending: GCC 12 warns falsely (-Wrestrict, PR 105329) on "'" + std::string(s).
std::string quoted(std::string_view s) {
  std::string r;
  r.reserve(s.size() + 2);
  r += '\'';
  r.append(s);
  r += '\'';
  return r;
}

ValueParse fail(std::string message) {
  ValueParse r;
  r.error = std::move(message);
  return r;
}

ValueParse ok(ValueData d, std::vector<std::string> warnings = {}) {
  ValueParse r;
  r.data = std::move(d);
  r.warnings = std::move(warnings);
  return r;
}

// Three numbers "x y z"; nullopt when the text is not exactly that.
std::optional<Eigen::Vector3d> parseVector3(std::string_view text) {
  const auto t = splitWs(text);
  if (t.size() != 3) return std::nullopt;
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    const auto x = parseNumber(t[static_cast<std::size_t>(i)]);
    if (!x) return std::nullopt;
    v[i] = *x;
  }
  return v;
}

std::string formatVector(const Eigen::Vector3d& v) {
  return formatNumber(v.x()) + " " + formatNumber(v.y()) + " " + formatNumber(v.z());
}

// Sum of letter axes; error text when a letter is unknown.
std::optional<Eigen::Vector3d> letterSum(std::string_view letters, std::string& error) {
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  for (char c : letters) {
    switch (c) {
      case 'A':
        v += Eigen::Vector3d::UnitX();
        break;
      case 'T':
        v -= Eigen::Vector3d::UnitX();
        break;
      case 'L':
        v += Eigen::Vector3d::UnitY();
        break;
      case 'R':
        v -= Eigen::Vector3d::UnitY();
        break;
      case 'U':
        v += Eigen::Vector3d::UnitZ();
        break;
      case 'D':
        v -= Eigen::Vector3d::UnitZ();
        break;
      default:
        error =
            "unknown direction letter '" + std::string(1, c) + "' (expected A, T, L, R, U or D)";
        return std::nullopt;
    }
  }
  return v;
}

ValueParse parseDirectionText(std::string_view text) {
  Direction d;
  if (text.substr(0, 3) == "Dir") {
    const std::string_view letters = text.substr(3);
    if (letters.empty()) return fail("expected letters A/T/L/R/U/D after 'Dir' in " + quoted(text));
    std::string err;
    const auto v = letterSum(letters, err);
    if (!v) return fail(err + " in " + quoted(text));
    d.symbol = std::string(text);
    d.given_B = *v;
  } else if (const auto v = parseVector3(text)) {
    d.given_B = *v;
  } else {
    return fail(
        "expected a direction: Dir + letters A/T/L/R/U/D (DirAL) or three numbers 'x y z', got " +
        quoted(text));
  }
  const double n = d.given_B.norm();
  if (!(n > 1e-12) || !std::isfinite(n))
    return fail("direction " + quoted(text) + " has no length (its parts cancel out)");
  d.unit_B = d.given_B / n;
  return ok(d);
}

// Palm normal for a roll about the forward axis (0 down, 90 left, 180 up, -90 right).
Eigen::Vector3d normalFromRoll(double roll_deg) {
  const double r = roll_deg * kPi / 180.0;
  return Eigen::Vector3d(0.0, std::sin(r), -std::cos(r));
}

double rollOf(const Eigen::Vector3d& n_B) {
  if (std::abs(n_B.y()) < 1e-12 && std::abs(n_B.z()) < 1e-12) return 0.0;
  return std::atan2(n_B.y(), -n_B.z()) * 180.0 / kPi;
}

ValueParse parsePalm(std::string_view text) {
  PalmOrientation p;
  if (text.substr(0, 4) == "Palm") {
    const std::string_view letters = text.substr(4);
    if (letters.empty()) return fail("expected letters L/R/U/D after 'Palm' in " + quoted(text));
    std::string err;
    const auto v = letterSum(letters, err);
    if (!v) return fail(err + " in " + quoted(text));
    if (std::abs(v->y()) < 1e-12 && std::abs(v->z()) < 1e-12)
      return fail("palm roll " + quoted(text) +
                  " names no roll (expected letters L/R/U/D, e.g. PalmU, PalmLU)");
    p.form = PalmOrientation::Form::kRoll;
    p.symbol = std::string(text);
    p.roll_deg = rollOf(*v);
    p.normal.symbol.clear();
    p.normal.given_B = *v;
    p.normal.unit_B = v->normalized();
    return ok(p);
  }
  if (text.substr(0, 3) == "Dir" || splitWs(text).size() == 3) {
    auto d = parseDirectionText(text);
    if (!d.data)
      return fail("expected a palm orientation (Palm… roll, Dir… direction or degrees): " +
                  d.error);
    p.form = PalmOrientation::Form::kDirection;
    p.normal = std::get<Direction>(*d.data);
    p.roll_deg = rollOf(p.normal.unit_B);
    return ok(p);
  }
  if (const auto deg = parseNumber(text)) {
    p.form = PalmOrientation::Form::kRollDegrees;
    p.roll_deg = *deg;
    p.normal.given_B = normalFromRoll(*deg);
    p.normal.unit_B = p.normal.given_B;
    return ok(p);
  }
  return fail(
      "expected a palm orientation: Palm + letters L/R/U/D (PalmLU), a Dir… direction or a roll in "
      "degrees, got " +
      quoted(text));
}

std::string canonicalLoc(std::string_view s) {
  for (const auto& a : kLocationAliases)
    if (s == a.spelled) return a.canonical;
  return std::string(s);
}

ValueParse parseLocation(std::string_view text) {
  Location l;
  if (const auto v = parseVector3(text)) {
    if (v->cwiseAbs().maxCoeff() > limits::kMaxCoordinate_cm)
      return fail("a location's coordinates lie within " +
                  std::to_string(static_cast<long>(limits::kMaxCoordinate_cm)) +
                  " cm of the body, got " + quoted(text));
    l.form = Location::Form::kVector;
    l.p_B_cm = *v;
    return ok(l);
  }
  const auto t = splitWs(text);
  if (t.empty() || t.size() > 3 || t[0].substr(0, 3) != "Loc")
    return fail(
        "expected a location: height, lateral and distance symbols (LocShoulder LocCenterLeft "
        "LocNorm) or three numbers 'x y z' in cm, got " +
        quoted(text));
  std::vector<std::string> warnings;
  // Height first; then lateral and/or distance in either order (a missing one takes its
  // default, as ACE reads "LocChest LocNorm").
  const std::string height = canonicalLoc(t[0]);
  const NamedValue* h = lookup(kHeights, height);
  if (!h) {
    if (lookup(kLaterals, height) || lookup(kDistances, height))
      return fail("a location starts with its height (" + names(kHeights) + "), got " +
                  quoted(t[0]));
    warnings.push_back("unknown height symbol " + quoted(t[0]) + "; using LocChest");
    h = lookup(kHeights, "LocChest");
  }
  const NamedValue* lat = nullptr;
  const NamedValue* dist = nullptr;
  for (std::size_t i = 1; i < t.size(); ++i) {
    const std::string s = canonicalLoc(t[i]);
    if (const auto* e = lookup(kLaterals, s); e && !lat) {
      lat = e;
    } else if (const auto* e2 = lookup(kDistances, s); e2 && !dist) {
      dist = e2;
    } else if (lookup(kHeights, s)) {
      return fail("location " + quoted(text) + " names two heights");
    } else if (lookup(kLaterals, s) || lookup(kDistances, s)) {
      return fail("location " + quoted(text) + " names " + quoted(t[i]) + " twice in one role");
    } else if (s.substr(0, 3) != "Loc") {
      return fail("expected a Loc… symbol in location " + quoted(text) + ", got " + quoted(t[i]));
    } else if (i == 1 && t.size() == 3) {
      warnings.push_back("unknown lateral symbol " + quoted(t[i]) + "; using LocCCenter");
      lat = lookup(kLaterals, "LocCCenter");
    } else {
      warnings.push_back("unknown distance symbol " + quoted(t[i]) + "; using LocNorm");
      dist = lookup(kDistances, "LocNorm");
    }
  }
  if (!lat) lat = lookup(kLaterals, "LocCCenter");
  if (!dist) dist = lookup(kDistances, "LocNorm");
  l.form = Location::Form::kSymbolic;
  l.height = h->name;
  l.lateral = lat->name;
  l.distance = dist->name;
  l.height_reach = h->value;
  l.lateral_deg = lat->value;
  l.distance_reach = dist->value;
  return ok(l, std::move(warnings));
}

ValueParse parseDistance(std::string_view text) {
  Distance d;
  if (const auto x = parseNumber(text)) {
    if (*x < 0) return fail("expected a distance ≥ 0 cm, got " + quoted(text));
    if (*x > limits::kMaxDistance_cm)
      return fail("a movement's distance is at most " + formatNumber(limits::kMaxDistance_cm) +
                  " cm, got " + quoted(text));
    d.cm = *x;
    return ok(d);
  }
  if (text.substr(0, 4) != "Dist")
    return fail("expected a distance: a number of cm or a Dist… symbol (" + names(kMoveDistances) +
                "), got " + quoted(text));
  d.symbol = std::string(text);
  if (const auto* e = lookup(kMoveDistances, text)) {
    d.cm = e->value;
    return ok(d);
  }
  d.cm = kDefaultMoveDistanceCm;
  return ok(d, {"unknown distance symbol " + quoted(text) + "; using DistNorm (20 cm)"});
}

template <std::size_t N>
ValueParse parseNamedNumber(std::string_view text, const std::array<NamedValue, N>& table,
                            const char* what) {
  NamedNumber n;
  if (const auto x = parseNumber(text)) {
    if (std::abs(*x) > limits::kMaxShapeValue)
      return fail(std::string("a ") + what + " lies within ±" +
                  formatNumber(limits::kMaxShapeValue) + ", got " + quoted(text));
    n.value = *x;
    return ok(n);
  }
  if (const auto* e = lookup(table, text)) {
    n.symbol = e->name;
    n.value = e->value;
    return ok(n);
  }
  return fail(std::string("expected a ") + what + ": a number or one of " + names(table) +
              ", got " + quoted(text));
}

bool isIdentStart(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z');
}
bool isIdent(char c) {
  return isIdentStart(c) || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

ValueParse parseHandShape(std::string_view text) {
  HandShape h;
  std::size_t i = 0;
  while (i < text.size() && isIdent(text[i])) ++i;
  if (i == 0 || !isIdentStart(text[0]))
    return fail(
        "expected a hand shape: a basic shape (BSflat, ASLa, …) then modifiers in parentheses, "
        "got " +
        quoted(text));
  h.basic = std::string(text.substr(0, i));
  while (i < text.size()) {
    if (isSpace(text[i])) {
      ++i;
      continue;
    }
    if (text[i] != '(')
      return fail("expected '(' to start a hand-shape modifier in " + quoted(text) +
                  " at character " + std::to_string(i + 1));
    const std::size_t close = text.find(')', i);
    if (close == std::string_view::npos)
      return fail("unclosed hand-shape modifier '(' in " + quoted(text));
    const std::string_view inner = text.substr(i + 1, close - i - 1);
    if (inner.find('(') != std::string_view::npos)
      return fail("nested '(' in hand-shape modifier in " + quoted(text));
    const auto tokens = splitWs(inner);
    if (tokens.empty()) return fail("empty hand-shape modifier '()' in " + quoted(text));
    std::vector<std::string> m;
    for (auto tk : tokens) m.emplace_back(tk);
    h.modifiers.push_back(std::move(m));
    i = close + 1;
  }
  std::vector<std::string> warnings;
  bool found = false;
  for (const auto& e : kShapes)
    if (h.basic == e.name) {
      h.extended = e.extended;
      found = true;
    }
  if (!found) {
    h.known = false;
    h.extended = kAllFingers;
    warnings.push_back("unknown basic hand shape " + quoted(h.basic) +
                       "; the robot uses the open hand");
  }
  return ok(h, std::move(warnings));
}

ValueParse parseCurveShape(std::string_view text) {
  static constexpr std::array<std::pair<const char*, CurveShape>, 4> kNames{
      {{"RightS", CurveShape::kRightS},
       {"RightC", CurveShape::kRightC},
       {"LeftC", CurveShape::kLeftC},
       {"LeftS", CurveShape::kLeftS}}};
  for (const auto& [n, s] : kNames)
    if (text == n) return ok(s);
  return fail("expected a curve shape (RightS, RightC, LeftC or LeftS), got " + quoted(text));
}

}  // namespace

const char* toString(ValueKind k) {
  switch (k) {
    case ValueKind::kHandShape:
      return "hand shape";
    case ValueKind::kDirection:
      return "direction";
    case ValueKind::kPalmOrientation:
      return "palm orientation";
    case ValueKind::kLocation:
      return "location";
    case ValueKind::kDistance:
      return "distance";
    case ValueKind::kCurveShape:
      return "curve shape";
    case ValueKind::kExtent:
      return "extent";
    case ValueKind::kRoundness:
      return "roundness";
    case ValueKind::kSkewedness:
      return "skewedness";
    case ValueKind::kSymbol:
      return "symbol";
  }
  return "?";
}

const char* toString(CurveShape s) {
  switch (s) {
    case CurveShape::kRightS:
      return "RightS";
    case CurveShape::kRightC:
      return "RightC";
    case CurveShape::kLeftC:
      return "LeftC";
    case CurveShape::kLeftS:
      return "LeftS";
  }
  return "?";
}

std::optional<double> parseNumber(std::string_view text) {
  text = trim(text);
  if (text.empty()) return std::nullopt;
  if (text.front() == '+') text.remove_prefix(1);
  double x = 0.0;
  const auto [p, ec] = std::from_chars(text.data(), text.data() + text.size(), x);
  if (ec != std::errc() || p != text.data() + text.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

std::string formatNumber(double x) {
  if (x == 0.0) return "0";  // also -0
  std::array<char, 64> buf{};
  const auto [p, ec] = std::to_chars(buf.data(), buf.data() + buf.size(), x);
  if (ec != std::errc()) return "nan";
  return std::string(buf.data(), p);
}

ValueParse parseValue(ValueKind kind, std::string_view text) {
  text = trim(text);
  if (text.empty())
    return fail(std::string("expected a ") + toString(kind) + ", got an empty value");
  if (text.front() == '$') {
    const std::string_view name = text.substr(1);
    bool good = !name.empty();
    for (char c : name) good = good && isIdent(c);
    if (!good)
      return fail("expected a placeholder name of letters, digits, '_' or '-' after '$', got " +
                  quoted(text));
    return ok(Placeholder{std::string(name)});
  }
  switch (kind) {
    case ValueKind::kHandShape:
      return parseHandShape(text);
    case ValueKind::kDirection:
      return parseDirectionText(text);
    case ValueKind::kPalmOrientation:
      return parsePalm(text);
    case ValueKind::kLocation:
      return parseLocation(text);
    case ValueKind::kDistance:
      return parseDistance(text);
    case ValueKind::kCurveShape:
      return parseCurveShape(text);
    case ValueKind::kExtent:
      return parseNamedNumber(text, kExtents, "curve extent");
    case ValueKind::kRoundness:
      return parseNamedNumber(text, kRoundness, "curve roundness");
    case ValueKind::kSkewedness:
      return parseNamedNumber(text, kSkewedness, "curve skewedness");
    case ValueKind::kSymbol:
      return ok(Symbol{std::string(text)});
  }
  return fail("unknown value kind");
}

namespace {
struct Formatter {
  std::string operator()(const Placeholder& p) const { return "$" + p.name; }
  std::string operator()(const HandShape& h) const {
    std::string s = h.basic;
    for (const auto& m : h.modifiers) {
      s += " (";
      for (std::size_t i = 0; i < m.size(); ++i) s += (i ? " " : "") + m[i];
      s += ")";
    }
    return s;
  }
  std::string operator()(const Direction& d) const {
    return d.symbol.empty() ? formatVector(d.given_B) : d.symbol;
  }
  std::string operator()(const PalmOrientation& p) const {
    switch (p.form) {
      case PalmOrientation::Form::kRoll:
        return p.symbol;
      case PalmOrientation::Form::kRollDegrees:
        return formatNumber(p.roll_deg);
      case PalmOrientation::Form::kDirection:
        return (*this)(p.normal);
    }
    return {};
  }
  std::string operator()(const Location& l) const {
    if (l.form == Location::Form::kVector) return formatVector(l.p_B_cm);
    return l.height + " " + l.lateral + " " + l.distance;
  }
  std::string operator()(const Distance& d) const {
    return d.symbol.empty() ? formatNumber(d.cm) : d.symbol;
  }
  std::string operator()(CurveShape s) const { return toString(s); }
  std::string operator()(const NamedNumber& n) const {
    return n.symbol.empty() ? formatNumber(n.value) : n.symbol;
  }
  std::string operator()(const Symbol& s) const { return s.text; }
};
}  // namespace

std::string format(const ValueData& v) {
  return std::visit(Formatter{}, v);
}

bool onlyIndexExtended(const HandShape& h) {
  return (h.extended & ~kThumb) == kIndex;
}
bool noFingerExtended(const HandShape& h) {
  return (h.extended & ~kThumb) == 0;
}

}  // namespace coverbal::murml
