#include "host/conditions/scenario.hpp"

#include <stdexcept>

#include <libxml/parser.h>
#include <libxml/tree.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <set>

#include "shared/util/json.hpp"

namespace coverbal::conditions {

namespace {

constexpr std::pair<GestureType, const char*> kTypes[] = {{GestureType::kDeictic, "deictic"},
                                                          {GestureType::kIconic, "iconic"},
                                                          {GestureType::kPantomimic, "pantomimic"},
                                                          {GestureType::kEmblem, "emblem"},
                                                          {GestureType::kBeat, "beat"},
                                                          {GestureType::kMetaphoric, "metaphoric"}};
constexpr std::pair<Transform, const char*> kTransforms[] = {
    {Transform::kMirrorLeftRight, "mirror_left_right"},
    {Transform::kMirrorUpDown, "mirror_up_down"},
    {Transform::kSwapSize, "swap_size"}};

Eigen::Vector3d vec3(const json::Value& v, const std::string& what) {
  const auto& a = v.asArray(what);
  if (a.size() != 3) throw json::Error(v.error(what + ": expected [x, y, z] in metres"));
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) p[i] = a[static_cast<std::size_t>(i)].asNumber(what);
  return p;
}

std::string optString(const json::Value& v, std::string_view key) {
  const json::Value* m = v.find(key);
  return m ? m->asString(key) : std::string();
}

template <class T>
const T* findByName(const std::vector<T>& v, std::string_view name) {
  for (const auto& x : v)
    if (x.name == name) return &x;
  return nullptr;
}

}  // namespace

const char* toString(GestureType t) {
  for (const auto& [k, n] : kTypes)
    if (k == t) return n;
  return "?";
}
std::optional<GestureType> parseGestureType(std::string_view s) {
  for (const auto& [k, n] : kTypes)
    if (s == n) return k;
  return std::nullopt;
}
const char* toString(Transform t) {
  for (const auto& [k, n] : kTransforms)
    if (k == t) return n;
  return "?";
}

const Place* Scenario::place(std::string_view n) const {
  return findByName(places, n);
}
const Utterance* Scenario::utterance(std::string_view id) const {
  for (const auto& u : utterances)
    if (u.id == id) return &u;
  return nullptr;
}
const GestureSpec* Scenario::gesture(std::string_view id) const {
  for (const auto& g : gestures)
    if (g.id == id) return &g;
  return nullptr;
}

Scenario loadScenario(const std::string& path) {
  const json::Value root = json::parseFile(path);
  Scenario s;
  s.source = path;
  s.name = root.at("name").asString("name");
  s.floor_z_m = root.at("floor_z_m").asNumber("floor_z_m");
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();

  for (const auto& f : root.at("furniture").asArray("furniture")) {
    Furniture fu;
    fu.name = f.at("name").asString("furniture[].name");
    fu.min_W_m = vec3(f.at("min_m"), "furniture[].min_m");
    fu.max_W_m = vec3(f.at("max_m"), "furniture[].max_m");
    fu.description = optString(f, "description");
    if (findByName(s.furniture, fu.name))
      throw json::Error(f.error("duplicate furniture '" + fu.name + "'"));
    if (!(fu.min_W_m.array() < fu.max_W_m.array()).all())
      throw json::Error(
          f.error("furniture '" + fu.name + "': min_m must be below max_m on every axis"));
    if (fu.min_W_m.z() < s.floor_z_m - 1e-9)
      throw json::Error(f.error("furniture '" + fu.name + "' reaches below the floor"));
    s.furniture.push_back(fu);
  }
  for (const auto& p : root.at("places").asArray("places")) {
    Place pl;
    pl.name = p.at("name").asString("places[].name");
    pl.p_W_m = vec3(p.at("p_W_m"), "places[].p_W_m");
    pl.description = optString(p, "description");
    if (pl.name.empty() || pl.name.find_first_of(" \t$") != std::string::npos)
      throw json::Error(
          p.error("place name '" + pl.name + "': expected a word usable as $placeholder"));
    if (s.place(pl.name)) throw json::Error(p.error("duplicate place '" + pl.name + "'"));
    if (pl.p_W_m.z() < s.floor_z_m)
      throw json::Error(p.error("place '" + pl.name + "' lies below the floor"));
    s.places.push_back(pl);
  }
  for (const auto& u : root.at("utterances").asArray("utterances")) {
    Utterance ut;
    ut.id = u.at("id").asString("utterances[].id");
    ut.role = u.at("role").asString("utterances[].role");
    ut.item = optString(u, "item");
    ut.chunks = static_cast<int>(u.at("chunks").asInt("utterances[].chunks"));
    const std::string file = u.at("file").asString("utterances[].file");
    ut.file = (dir / file).string();
    if (s.utterance(ut.id)) throw json::Error(u.error("duplicate utterance '" + ut.id + "'"));
    if (ut.role != "greeting" && ut.role != "instruction" && ut.role != "farewell")
      throw json::Error(
          u.at("role").error("role '" + ut.role + "': expected greeting, instruction or farewell"));
    if (ut.chunks < 1 || ut.chunks > 8)
      throw json::Error(u.at("chunks").error("chunks: expected 1 to 8"));
    if (!std::filesystem::is_regular_file(ut.file))
      throw json::Error(u.at("file").error("no MURML file '" + ut.file + "'"));
    s.utterances.push_back(ut);
  }
  for (const auto& g : root.at("gestures").asArray("gestures")) {
    GestureSpec gs;
    gs.id = g.at("id").asString("gestures[].id");
    gs.utterance = g.at("utterance").asString("gestures[].utterance");
    gs.chunk = static_cast<int>(g.at("chunk").asInt("gestures[].chunk"));
    gs.target = optString(g, "target");
    gs.meaning = optString(g, "meaning");
    const std::string type = g.at("type").asString("gestures[].type");
    const auto t = parseGestureType(type);
    if (!t)
      throw json::Error(g.at("type").error(
          "type '" + type + "': expected deictic, iconic, pantomimic, emblem, beat or metaphoric"));
    gs.type = *t;
    if (s.gesture(gs.id)) throw json::Error(g.error("duplicate gesture '" + gs.id + "'"));
    const Utterance* u = s.utterance(gs.utterance);
    if (!u) throw json::Error(g.at("utterance").error("no utterance '" + gs.utterance + "'"));
    if (gs.chunk < 1 || gs.chunk > u->chunks)
      throw json::Error(g.at("chunk").error("chunk " + std::to_string(gs.chunk) + ": utterance '" +
                                            u->id + "' has " + std::to_string(u->chunks) +
                                            " chunks"));
    if (gs.type == GestureType::kDeictic && !s.place(gs.target))
      throw json::Error(
          g.error("deictic gesture '" + gs.id + "' needs a \"target\" naming a place"));
    if (const json::Value* inc = g.find("incongruent")) {
      IncongruentVariant v;
      const std::string tr = inc->at("transform").asString("incongruent.transform");
      const auto it = std::find_if(std::begin(kTransforms), std::end(kTransforms),
                                   [&](const auto& p) { return tr == p.second; });
      if (it == std::end(kTransforms))
        throw json::Error(inc->at("transform")
                              .error("transform '" + tr +
                                     "': expected mirror_left_right, mirror_up_down or swap_size"));
      v.transform = it->first;
      v.meaning = optString(*inc, "meaning");
      if (gs.type == GestureType::kDeictic) {
        if (v.transform == Transform::kSwapSize)
          throw json::Error(
              inc->error("a deictic's incongruent variant mirrors its target (mirror_left_right or "
                         "mirror_up_down)"));
        v.target = inc->at("target").asString("incongruent.target");
        if (!s.place(v.target))
          throw json::Error(inc->at("target").error("no place '" + v.target + "'"));
        if (v.target == gs.target)
          throw json::Error(inc->at("target").error("the mirrored target must be another place"));
        v.replace.push_back({"$" + gs.target, "$" + v.target});
      } else if (gs.type == GestureType::kIconic) {
        if (v.transform != Transform::kSwapSize)
          throw json::Error(
              inc->error("an iconic's incongruent variant swaps its size (swap_size)"));
        std::set<std::string> froms;
        for (const auto& r : inc->at("replace").asArray("incongruent.replace")) {
          Replacement rp{r.at("from").asString("replace[].from"),
                         r.at("to").asString("replace[].to")};
          if (rp.from.empty() || rp.from == rp.to || !froms.insert(rp.from).second)
            throw json::Error(
                r.error("a substitution needs a non-empty 'from', unique in the gesture, and a "
                        "different 'to'"));
          v.replace.push_back(rp);
        }
        if (v.replace.empty())
          throw json::Error(inc->error("swap_size needs at least one substitution"));
      } else {
        throw json::Error(inc->error(
            std::string("only deictic and iconic gestures have incongruent variants, not ") +
            toString(gs.type)));
      }
      gs.incongruent = v;
    }
    s.gestures.push_back(gs);
  }
  std::set<std::string> seen;
  for (const auto& id : root.at("incongruent_default").asArray("incongruent_default")) {
    const std::string& name = id.asString("incongruent_default[]");
    const GestureSpec* g = s.gesture(name);
    if (!g || !g->incongruent)
      throw json::Error(id.error("'" + name + "' is not a gesture with an incongruent variant"));
    if (!seen.insert(name).second) throw json::Error(id.error("'" + name + "' is listed twice"));
    s.incongruent_default.push_back(name);
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Consistency with the MURML files.

namespace {

using XmlDocPtr = std::unique_ptr<xmlDoc, decltype(&xmlFreeDoc)>;

std::string str(const xmlChar* s) {
  return s ? reinterpret_cast<const char*>(s) : "";
}
std::string name(const xmlNode* n) {
  return str(n->name);
}
std::string attr(const xmlNode* n, const char* a) {
  xmlChar* v = xmlGetProp(n, BAD_CAST a);
  std::string s = str(v);
  xmlFree(v);
  return s;
}

// Every attribute value of n and its descendants.
void collectAttributes(const xmlNode* n, std::vector<std::string>& out) {
  for (const xmlAttr* a = n->properties; a; a = a->next)
    out.push_back(attr(n, reinterpret_cast<const char*>(a->name)));
  for (const xmlNode* c = n->children; c; c = c->next)
    if (c->type == XML_ELEMENT_NODE) collectAttributes(c, out);
}

const xmlNode* child(const xmlNode* n, const char* element) {
  for (const xmlNode* c = n ? n->children : nullptr; c; c = c->next)
    if (c->type == XML_ELEMENT_NODE && name(c) == element) return c;
  return nullptr;
}

}  // namespace

std::vector<std::string> checkScenarioFiles(const Scenario& s) {
  std::vector<std::string> problems;
  for (const auto& u : s.utterances) {
    const std::string where = u.file + ": ";
    XmlDocPtr doc(xmlReadFile(u.file.c_str(), nullptr,
                              XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING),
                  xmlFreeDoc);
    if (!doc) {
      problems.push_back(where + "not well-formed XML");
      continue;
    }
    const xmlNode* utt = child(xmlDocGetRootElement(doc.get()), "utterance");
    const xmlNode* spec = child(utt, "specification");
    if (!utt || !spec) {
      problems.push_back(where + "expected <definition><utterance><specification>");
      continue;
    }
    // Chunk of each time marker: 1 + the chunk borders at or before it.
    std::map<std::string, int> chunk_of;
    int chunk = 1;
    for (const xmlNode* c = spec->children; c; c = c->next) {
      if (c->type != XML_ELEMENT_NODE || name(c) != "time") continue;
      if (attr(c, "chunkborder") == "true") ++chunk;
      chunk_of[attr(c, "id")] = chunk;
    }
    if (chunk != u.chunks)
      problems.push_back(where + "has " + std::to_string(chunk) + " chunks, the scenario says " +
                         std::to_string(u.chunks));
    // Gestures in the file.
    std::map<std::string, const xmlNode*> in_file;
    for (const xmlNode* bs = utt->children; bs; bs = bs->next) {
      if (bs->type != XML_ELEMENT_NODE || name(bs) != "behaviorspec") continue;
      for (const xmlNode* g = bs->children; g; g = g->next)
        if (g->type == XML_ELEMENT_NODE && name(g) == "gesture") in_file[attr(g, "id")] = g;
    }
    std::set<std::string> declared;
    for (const auto& gs : s.gestures) {
      if (gs.utterance != u.id) continue;
      declared.insert(gs.id);
      const auto it = in_file.find(gs.id);
      if (it == in_file.end()) {
        problems.push_back(where + "no <gesture id=\"" + gs.id + "\">");
        continue;
      }
      const xmlNode* g = it->second;
      const std::string gw = where + "gesture " + gs.id + ": ";
      const std::string ftype = attr(child(g, "function"), "type");
      if (ftype != toString(gs.type))
        problems.push_back(gw + "<function type=\"" + ftype + "\">, the scenario says " +
                           toString(gs.type));
      if (gs.id.find(std::string("_") + toString(gs.type) + "_") == std::string::npos)
        problems.push_back(gw + "the id does not carry its type (gNN_" + toString(gs.type) +
                           "_...)");
      const xmlNode* aff = child(g, "affiliate");
      const std::string onset = aff ? attr(aff, "onset") : "";
      const auto ci = chunk_of.find(onset);
      if (ci == chunk_of.end())
        problems.push_back(gw + "no affiliate onset naming a <time id>");
      else if (ci->second != gs.chunk)
        problems.push_back(gw + "its affiliate lies in chunk " + std::to_string(ci->second) +
                           ", the scenario says " + std::to_string(gs.chunk));
      std::vector<std::string> values;
      collectAttributes(g, values);
      auto has = [&](const std::string& v) {
        return std::find(values.begin(), values.end(), v) != values.end();
      };
      if (gs.type == GestureType::kDeictic && !has("$" + gs.target))
        problems.push_back(gw + "does not point at $" + gs.target);
      if (gs.incongruent)
        for (const auto& r : gs.incongruent->replace)
          if (!has(r.from))
            problems.push_back(gw + "substitution 'from' value '" + r.from +
                               "' is not in the gesture");
    }
    for (const auto& [id, node] : in_file) {
      (void)node;
      if (!declared.count(id))
        problems.push_back(where + "gesture " + id + " is not in the scenario");
    }
    // Placeholders must be places.
    std::vector<std::string> values;
    collectAttributes(utt, values);
    for (const auto& v : values)
      if (!v.empty() && v[0] == '$' && !s.place(v.substr(1)))
        problems.push_back(where + "placeholder " + v + " is not a place of the scenario");
  }
  return problems;
}

std::optional<Scenario> scenarioListing(const std::string& murml_path,
                                        const std::string& scenario_path,
                                        std::string* utterance_id) {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (!scenario_path.empty()) {
    candidates.push_back(scenario_path);
  } else {
    std::error_code ec;
    const fs::path dir = fs::path(murml_path).parent_path().empty()
                             ? fs::path(".")
                             : fs::path(murml_path).parent_path();
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (name.size() > 14 && name.ends_with(".scenario.json")) candidates.push_back(e.path());
    }
    std::sort(candidates.begin(), candidates.end());
  }
  std::error_code ec;
  const fs::path me = fs::weakly_canonical(murml_path, ec);
  for (const auto& c : candidates) {
    Scenario s;
    try {
      s = loadScenario(c.string());
    } catch (const std::exception&) {
      if (!scenario_path.empty()) throw;
      continue;
    }
    for (const auto& u : s.utterances)
      if (fs::weakly_canonical(u.file, ec) == me) {
        if (utterance_id) *utterance_id = u.id;
        return s;
      }
  }
  if (!scenario_path.empty())
    throw ScenarioDoesNotList(scenario_path + ": error: the scenario does not list " + murml_path);
  return std::nullopt;
}

}  // namespace coverbal::conditions
