// The kitchen scenario as authored in examples/kitchen/: the structure STUDY.md prescribes, the
// places against the reference robot, and consistency with the MURML files.
#include "host/conditions/scenario.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "shared/util/json.hpp"

namespace coverbal::conditions {
namespace {

const char* kScenario = "examples/kitchen/kitchen.scenario.json";

TEST(StudyScenario, KitchenHasTheStudysStructure) {
  const Scenario s = loadScenario(kScenario);
  ASSERT_EQ(s.utterances.size(), 11u);
  EXPECT_EQ(s.utterances.front().role, "greeting");
  EXPECT_EQ(s.utterances.back().role, "farewell");
  int instructions = 0, chunks = 0, two = 0, three = 0;
  for (const auto& u : s.utterances)
    if (u.role == "instruction") {
      ++instructions;
      chunks += u.chunks;
      two += u.chunks == 2;
      three += u.chunks == 3;
      EXPECT_FALSE(u.item.empty());
    }
  EXPECT_EQ(instructions, 9);
  EXPECT_EQ(two + three, 9);  // only two- and three-chunk instructions
  EXPECT_EQ(chunks, 21);      // one gesture phrase per chunk

  std::map<GestureType, int> types;
  std::map<std::pair<std::string, int>, int> per_chunk;
  int framing = 0;
  for (const auto& g : s.gestures) {
    const Utterance* u = s.utterance(g.utterance);
    ASSERT_NE(u, nullptr);
    if (u->role != "instruction") {
      ++framing;
      EXPECT_FALSE(g.incongruent.has_value()) << g.id;  // greeting and farewell are never changed
      continue;
    }
    ++types[g.type];
    ++per_chunk[{g.utterance, g.chunk}];
    EXPECT_EQ(g.incongruent.has_value(),
              g.type == GestureType::kDeictic || g.type == GestureType::kIconic)
        << g.id;
  }
  EXPECT_EQ(
      types[GestureType::kDeictic] + types[GestureType::kIconic] + types[GestureType::kPantomimic],
      21);
  EXPECT_GT(types[GestureType::kDeictic], 0);
  EXPECT_GT(types[GestureType::kIconic], 0);
  EXPECT_GT(types[GestureType::kPantomimic], 0);
  EXPECT_EQ(per_chunk.size(), 21u);
  for (const auto& [key, n] : per_chunk) EXPECT_EQ(n, 1) << key.first << " chunk " << key.second;
  EXPECT_GE(framing, 2);                         // greeting and farewell gesture too
  EXPECT_EQ(s.incongruent_default.size(), 11u);  // 11 of 21 non-matching, as in the paper
}

TEST(StudyScenario, MurmlFilesAgreeWithTheScenario) {
  const Scenario s = loadScenario(kScenario);
  const auto problems = checkScenarioFiles(s);
  for (const auto& p : problems) ADD_FAILURE() << p;
  EXPECT_TRUE(problems.empty());
}

// Places lie where the reference robot (shoulders at z = 0.42 m, y = ±0.22 m in W) can sensibly
// point and look: in front of or beside it, not behind, and within a few metres; furniture
// fits between floor and ceiling.
TEST(StudyScenario, PlacesArePlausibleForTheReferenceRobot) {
  const Scenario s = loadScenario(kScenario);
  for (const auto& p : s.places) {
    EXPECT_GE(p.p_W_m.x(), 0.0) << p.name;  // not behind the robot
    EXPECT_LT(p.p_W_m.norm(), 2.5) << p.name;
    EXPECT_GT(p.p_W_m.z(), s.floor_z_m) << p.name;
  }
  for (const auto& f : s.furniture) {  // between the floor and a 2.2 m ceiling
    EXPECT_GE(f.min_W_m.z(), s.floor_z_m) << f.name;
    EXPECT_LE(f.max_W_m.z(), s.floor_z_m + 2.2) << f.name;
  }
  // Every deictic target is on or in a piece of furniture (within 10 cm of its box).
  for (const auto& g : s.gestures) {
    if (g.type != GestureType::kDeictic) continue;
    for (const std::string& name : {g.target, g.incongruent ? g.incongruent->target : g.target}) {
      const Place* p = s.place(name);
      ASSERT_NE(p, nullptr);
      bool near_furniture = false;
      for (const auto& f : s.furniture) {
        const Eigen::Vector3d d = (p->p_W_m.cwiseMax(f.min_W_m).cwiseMin(f.max_W_m) - p->p_W_m);
        near_furniture = near_furniture || d.norm() <= 0.10;
      }
      EXPECT_TRUE(near_furniture) << name;
    }
  }
}

// A mirrored deictic must really point elsewhere along its axis: left/right moves the target
// sideways by ≥ 0.3 m at about the same height, up/down moves it by ≥ 0.5 m in height.
TEST(StudyScenario, MirroredTargetsAreMirrored) {
  const Scenario s = loadScenario(kScenario);
  int mirrored = 0;
  for (const auto& g : s.gestures) {
    if (g.type != GestureType::kDeictic || !g.incongruent) continue;
    const Eigen::Vector3d a = s.place(g.target)->p_W_m, b = s.place(g.incongruent->target)->p_W_m;
    if (g.incongruent->transform == Transform::kMirrorLeftRight) {
      EXPECT_GE(std::abs(a.y() - b.y()), 0.3) << g.id;
      EXPECT_LE(std::abs(a.z() - b.z()), 0.3) << g.id;
    } else {
      ASSERT_EQ(g.incongruent->transform, Transform::kMirrorUpDown) << g.id;
      EXPECT_GE(std::abs(a.z() - b.z()), 0.5) << g.id;
    }
    ASSERT_EQ(g.incongruent->replace.size(), 1u);
    EXPECT_EQ(g.incongruent->replace[0].from, "$" + g.target);
    ++mirrored;
  }
  EXPECT_GT(mirrored, 0);
}

class ScenarioErrors : public ::testing::Test {
 protected:
  // Writes the kitchen scenario with one textual edit into a temporary folder beside copies of
  // its MURML files and returns the load error.
  std::string loadEdited(const std::string& from, const std::string& to) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("coverbal_scenario_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    for (const auto& e : std::filesystem::directory_iterator("examples/kitchen"))
      std::filesystem::copy_file(e.path(), dir / e.path().filename(),
                                 std::filesystem::copy_options::overwrite_existing);
    std::ifstream in(kScenario);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto pos = text.find(from);
    EXPECT_NE(pos, std::string::npos) << from;
    if (pos != std::string::npos) text.replace(pos, from.size(), to);
    const auto path = dir / "edited.json";
    std::ofstream(path) << text;
    std::string message;
    try {
      loadScenario(path.string());
    } catch (const json::Error& e) {
      message = e.what();
    }
    std::filesystem::remove_all(dir);
    return message;
  }
};

TEST_F(ScenarioErrors, NameTheProblemAndItsLocation) {
  auto expectError = [&](const std::string& from, const std::string& to, const std::string& part) {
    const std::string m = loadEdited(from, to);
    EXPECT_NE(m.find(part), std::string::npos) << "message: " << m;
    EXPECT_NE(m.find("edited.json:"), std::string::npos) << m;
  };
  expectError("\"type\": \"pantomimic\", \"meaning\": \"pulling a drawer open\"}",
              "\"type\": \"pantomimic\", \"meaning\": \"x\", \"incongruent\": {\"transform\": "
              "\"swap_size\"}}",
              "only deictic and iconic gestures have incongruent variants, not pantomimic");
  expectError("\"target\": \"upper_cupboard_left\"}}", "\"target\": \"attic\"}}",
              "no place 'attic'");
  expectError("\"chunk\": 3, \"type\": \"deictic\", \"target\": \"right_drawer\"",
              "\"chunk\": 4, \"type\": \"deictic\", \"target\": \"right_drawer\"",
              "chunk 4: utterance 'instruction2' has 3 chunks");
  expectError("\"file\": \"instruction5.murml\"", "\"file\": \"missing.murml\"", "no MURML file");
  expectError("\"type\": \"iconic\", \"meaning\": \"a tall, slim cylinder\"",
              "\"type\": \"symbolic\", \"meaning\": \"a tall, slim cylinder\"",
              "type 'symbolic': expected deictic");
  expectError("\"g01_iconic_thermos\", \"g02_deictic_upper_cupboard_right\"",
              "\"g01_iconic_thermos\", \"g04_pantomimic_open_right_drawer\"",
              "'g04_pantomimic_open_right_drawer' is not a gesture with an incongruent variant");
  expectError("[0.30, -0.70, 0.90]", "[0.30, -0.70]", "expected [x, y, z] in metres");
}

}  // namespace
}  // namespace coverbal::conditions
