// The study scenario (examples/kitchen/kitchen.scenario.json): the kitchen's furniture and the
// places gestures point at, in the robot's torso frame W (x forward, y left, z up, m); the fixed
// sequence of utterances (MURML files); and every gesture with its type, chunk and — for the
// deictic and iconic ones — the non-matching variant the incongruent condition may use.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace coverbal::conditions {

struct Place {
  std::string name;  // bound to the MURML placeholder `$name`
  Eigen::Vector3d p_W_m = Eigen::Vector3d::Zero();
  std::string description;
};

struct Furniture {
  std::string name;
  Eigen::Vector3d min_W_m = Eigen::Vector3d::Zero();  // axis-aligned box in W
  Eigen::Vector3d max_W_m = Eigen::Vector3d::Zero();
  std::string description;
};

struct Utterance {
  std::string id;
  std::string file;  // resolved: relative to the scenario file's folder
  std::string role;  // greeting | instruction | farewell
  std::string item;  // instructions: the object
  int chunks = 1;
};

enum class GestureType { kDeictic, kIconic, kPantomimic, kEmblem, kBeat, kMetaphoric };
const char* toString(GestureType t);
std::optional<GestureType> parseGestureType(std::string_view s);

// A textual substitution of one form value inside one gesture: every attribute of the gesture's
// elements whose whole text equals `from` becomes `to` (all substitutions of a gesture apply
// simultaneously to the text as written).
struct Replacement {
  std::string from;
  std::string to;
};

enum class Transform { kMirrorLeftRight, kMirrorUpDown, kSwapSize };
const char* toString(Transform t);

// The natural but semantically non-matching variant of a gesture.
struct IncongruentVariant {
  Transform transform = Transform::kSwapSize;
  std::string target;                // deictic: the mirrored place pointed at instead
  std::string meaning;               // iconic: what the variant shows
  std::vector<Replacement> replace;  // iconic: value substitutions; deictic: derived ($a → $b)
};

struct GestureSpec {
  std::string id;
  std::string utterance;
  int chunk = 1;  // 1-based chunk of the utterance the gesture belongs to
  GestureType type = GestureType::kDeictic;
  std::string target;  // deictic: the place pointed at and looked at
  std::string meaning;
  std::optional<IncongruentVariant> incongruent;
};

struct Scenario {
  std::string name;
  std::string source;  // the file it was read from
  double floor_z_m = 0.0;
  std::vector<Furniture> furniture;
  std::vector<Place> places;
  std::vector<Utterance> utterances;  // the fixed sequence, in order
  std::vector<GestureSpec> gestures;  // in utterance order
  std::vector<std::string> incongruent_default;

  const Place* place(std::string_view name) const;
  const Utterance* utterance(std::string_view id) const;
  const GestureSpec* gesture(std::string_view id) const;
};

// Reads and validates a scenario: unique names; places and furniture finite and above the floor;
// utterances' files exist; a gesture's utterance, chunk (1..chunks) and target place exist;
// incongruent variants only for deictics (a mirror transform to another place) and iconics
// (swap_size with substitutions); the default incongruent set names such gestures once each.
// Throws json::Error naming file:line:col.
Scenario loadScenario(const std::string& path);

// Thrown by scenarioListing when the scenario given does not list the file.
struct ScenarioDoesNotList : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// The study scenario that lists `murml_path` as one of its utterances: `scenario_path` if given
// (std::runtime_error when it cannot be read, ScenarioDoesNotList when it does not list the
// file), else the first
// *.scenario.json beside the file that does (unreadable ones there are skipped). *utterance_id
// gets the utterance's id in it. nullopt: none lists it.
std::optional<Scenario> scenarioListing(const std::string& murml_path,
                                        const std::string& scenario_path,
                                        std::string* utterance_id = nullptr);

// Checks the scenario against its MURML files (read with libxml2, no external DTDs): each
// gesture stands in its utterance's file with the same id, <function type>, the chunk its
// affiliate onset falls in, its target as a `$placeholder`; every substitution's `from` occurs in
// the gesture; every placeholder of the files is a place; each file has the declared number of
// chunks. Returns one message per problem (empty: consistent).
std::vector<std::string> checkScenarioFiles(const Scenario& s);

}  // namespace coverbal::conditions
