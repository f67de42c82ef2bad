// The MURML reader: the real corpus, the paper's Fig. 3 example, the three dialects, and every
// kind of error with its file:line:col and element path.
#include "host/murml/parser.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "host/murml/json_dump.hpp"
#include "shared/util/json.hpp"

namespace coverbal::murml {
namespace {

namespace fs = std::filesystem;

const fs::path kCorpus = MURML_CORPUS_DIR;
const fs::path kExamples = MURML_EXAMPLES_DIR;

std::string all(const ParseResult& r) {
  std::string s;
  for (const auto& d : r.diagnostics) s += d.str() + "\n";
  return s;
}

const Document& doc(const ParseResult& r) {
  if (!r.document) throw std::runtime_error("no document:\n" + all(r));
  return *r.document;
}

// Exactly one error, and it reads `expected` (the full "file:line:col: error: …" text).
void expectOneError(const std::string& xml, const std::string& expected) {
  SCOPED_TRACE(xml);
  const ParseResult r = parse(xml, "t.murml");
  EXPECT_FALSE(r.ok());
  ASSERT_EQ(r.errorCount(), 1) << all(r);
  for (const auto& d : r.diagnostics)
    if (d.severity == Severity::kError) {
      EXPECT_EQ(d.str(), expected);
    }
}

// At least one error whose text contains `fragment`.
void expectErrorContaining(const std::string& xml, const std::string& fragment) {
  SCOPED_TRACE(xml);
  const ParseResult r = parse(xml, "t.murml");
  EXPECT_FALSE(r.ok());
  bool found = false;
  for (const auto& d : r.diagnostics)
    found =
        found || (d.severity == Severity::kError && d.str().find(fragment) != std::string::npos);
  EXPECT_TRUE(found) << "no error containing '" << fragment << "' in:\n" << all(r);
}

std::string ace(const std::string& constraints,
                const std::string& timing = "<timing onset=\"1\" end=\"2\"/>",
                const std::string& spec = "") {
  return "<definition><utterance>" + spec + "<behaviorspec><gesture id=\"g\">" + timing +
         "<constraints>" + constraints +
         "</constraints></gesture></behaviorspec></utterance></definition>";
}

TEST(MurmlCorpus, EveryFileParsesWithoutError) {
  // The corpus lives beside the repository (../shared/murml-corpus); a missing folder is a
  // failure, never a skip, so a CI checkout without it is noticed.
  ASSERT_TRUE(fs::is_directory(kCorpus)) << "MURML corpus folder missing: " << kCorpus;
  int files = 0;
  for (const auto& e : fs::directory_iterator(kCorpus)) {
    SCOPED_TRACE(e.path().string());
    const auto ext = e.path().extension();
    if (ext != ".us" && ext != ".xml") continue;
    ++files;
    const ParseResult r = parseFile(e.path().string());
    EXPECT_TRUE(r.ok()) << all(r);
    EXPECT_EQ(r.errorCount(), 0) << all(r);
    ASSERT_TRUE(r.document.has_value()) << e.path();
    EXPECT_FALSE(r.document->utterances.empty());
    EXPECT_FALSE(r.document->utterances[0].gestures.empty()) << e.path();
    // The dump of every corpus file is valid enough to contain its dialect.
    const json::Value dump = json::parse(toJson(*r.document, r.diagnostics), e.path().string());
    EXPECT_EQ(dump.at("dialect").asString(), toString(r.document->dialect));
  }
  EXPECT_EQ(files, 9) << "the corpus README lists 9 files";
}

TEST(MurmlCorpus, TypedContentOfTheRealFiles) {
  {
    const ParseResult r = parseFile((kCorpus / "01_fo_reissverschluss.us").string());
    const Gesture& g = doc(r).utterances.at(0).gestures.at(0);
    EXPECT_EQ(doc(r).dialect, Dialect::kAceUtterance);
    ASSERT_TRUE(g.timing.has_value());
    EXPECT_DOUBLE_EQ(g.timing->onset_s, 1.0);
    EXPECT_DOUBLE_EQ(g.timing->end_s, 3.0);
    const Constraint& par = g.constraints.at(0);
    ASSERT_EQ(par.children.size(), 10u);
    const Constraint& dyn = par.children[8];
    EXPECT_EQ(dyn.type, ConstraintType::kDynamic);
    EXPECT_EQ(dyn.scope, "right_arm");
    ASSERT_EQ(dyn.elements.size(), 4u);
    EXPECT_EQ(std::get<Direction>(dyn.elements[0].find("direction")->data).unit_B,
              Eigen::Vector3d(0, 0, 1));
    EXPECT_DOUBLE_EQ(std::get<Distance>(dyn.elements[0].find("distance")->data).cm, 40.0);
    const Constraint& gaze = par.children[9];
    EXPECT_TRUE(gaze.point_to);
    EXPECT_EQ(gaze.value->kind, ValueKind::kLocation);
    EXPECT_EQ(std::get<Location>(gaze.value->data).p_B_cm, Eigen::Vector3d(100, 0, 0));
  }
  {
    const ParseResult r = parseFile((kCorpus / "09_geloro_giesskanne.us").string());
    const Constraint& dyn = doc(r).utterances[0].gestures[0].constraints[0].children.at(4);
    const DynamicElement& curve = dyn.elements.at(1);
    EXPECT_EQ(curve.type, DynamicElementType::kCurve);
    EXPECT_EQ(std::get<CurveShape>(curve.find("shape")->data), CurveShape::kLeftC);
    EXPECT_DOUBLE_EQ(std::get<NamedNumber>(curve.find("extent")->data).value,
                     0.6);  // written "extension"
    EXPECT_EQ(std::get<Direction>(curve.find("normal")->data).unit_B, Eigen::Vector3d(0, 0, 1));
  }
  {
    const ParseResult r = parseFile((kCorpus / "20_saluzafo_erde.us").string());
    const Utterance& u = doc(r).utterances[0];
    ASSERT_EQ(u.gestures.size(), 3u);
    EXPECT_EQ(u.gestures[1].behaviorspec_id, "gesture_part2");
    const Constraint& sym = u.gestures[0].constraints.at(0);
    EXPECT_EQ(sym.type, ConstraintType::kSymmetrical);
    EXPECT_EQ(sym.dominant, "right_arm");
    EXPECT_TRUE(sym.symmetry.mirror_sagittal);
    EXPECT_FALSE(sym.symmetry.mirror_transversal);
    EXPECT_EQ(*sym.center_B_cm, Eigen::Vector3d::Zero());
    const auto& seq = sym.children.at(0).children.at(1);
    EXPECT_EQ(seq.type, ConstraintType::kSequence);
    EXPECT_EQ(std::get<Location>(seq.children.at(0).elements.at(0).find("end")->data).distance,
              "LocStretched");
  }
  {
    const ParseResult r = parseFile((kCorpus / "gestures_single-wave.xml").string());
    EXPECT_EQ(doc(r).dialect, Dialect::kMurmlDescription);
    const Constraint& dyn = doc(r).utterances[0].gestures[0].constraints.at(0);
    ASSERT_TRUE(dyn.keyframing.has_value());
    EXPECT_EQ(dyn.keyframing->mode, "spline");
    EXPECT_DOUBLE_EQ(*dyn.keyframing->easescale, 5.0);
    EXPECT_EQ(*dyn.keyframing->priority, 50);
    const auto& frames = dyn.keyframing->phases.at(0).frames;
    ASSERT_EQ(frames.size(), 5u);
    EXPECT_DOUBLE_EQ(frames[1].ftime_s, 1.3);
    EXPECT_EQ(frames[0].posture.skeleton, "Humanoid");
    EXPECT_EQ(frames[0].posture.joints.at(0).joint, "r_elbow");
    EXPECT_EQ(frames[0].posture.joints.at(0).values_deg, (std::vector<double>{0, 53, 0}));
    EXPECT_EQ(frames[0].posture.joints.size(), 19u);
  }
  {
    const ParseResult r = parseFile((kCorpus / "gestures_Pnt-LocDir.xml").string());
    const Constraint& par = doc(r).utterances[0].gestures[0].constraints.at(0);
    EXPECT_EQ(std::get<Placeholder>(par.children.at(1).value->data).name, "refdir");
    EXPECT_EQ(par.children.at(1).value->kind, ValueKind::kDirection);
    EXPECT_EQ(par.children.at(2).value->kind, ValueKind::kLocation);  // pointTo reads a location
    EXPECT_EQ(par.children.at(3).scope, "head");
  }
  {
    const ParseResult r = parseFile((kCorpus / "gestures_offerInformationRight.xml").string());
    const Constraint& chop = doc(r).utterances[0].gestures[0].constraints.at(0).children.at(0);
    EXPECT_EQ(chop.elements.at(0).type, DynamicElementType::kChop);
    EXPECT_EQ(chop.elements[0].find("start")->kind, ValueKind::kDirection);
  }
  {
    const ParseResult r = parseFile((kCorpus / "gestures_voila_center.xml").string());
    const Constraint& par = doc(r).utterances[0].gestures[0].constraints.at(0);
    EXPECT_EQ(std::get<HandShape>(par.children.at(1).elements.at(0).find("end")->data).basic,
              "BSflat");
    EXPECT_EQ(std::get<Direction>(par.children.at(2).elements.at(0).find("end")->data).given_B,
              Eigen::Vector3d(3, -1, 0));
    EXPECT_EQ(
        std::get<PalmOrientation>(par.children.at(3).elements.at(0).find("start")->data).symbol,
        "PalmLU");
  }
}

// Salem et al., Fig. 3: "The bathroom is <time t1/> over there. <time t2/>" with a right-hand
// flat-hand gesture, palm right, extended fingers away, at shoulder height centre-left stretched.
TEST(MurmlBathroom, Fig3ParsesIntoTheExpectedValues) {
  for (const fs::path& p :
       {kExamples / "bathroom.murml", kCorpus.parent_path() / "examples" / "bathroom.murml"}) {
    SCOPED_TRACE(p.string());
    ASSERT_TRUE(fs::exists(p)) << p;
    const ParseResult r = parseFile(p.string());
    ASSERT_TRUE(r.ok()) << all(r);
    EXPECT_TRUE(r.diagnostics.empty()) << all(r);
    const Utterance& u = doc(r).utterances.at(0);
    ASSERT_EQ(u.speech.size(), 1u);
    const Speech& s = u.speech[0];
    EXPECT_EQ(s.text, "The bathroom is over there.");
    ASSERT_EQ(s.markers.size(), 2u);
    EXPECT_EQ(s.markers[0].id, "t1");
    EXPECT_EQ(s.text.substr(s.markers[0].offset), "over there.");
    EXPECT_EQ(s.words.at(s.markers[0].word_index), "over");
    EXPECT_EQ(s.markers[1].offset, s.text.size());
    EXPECT_EQ(s.markers[1].word_index, s.words.size());
    const Gesture& g = u.gestures.at(0);
    EXPECT_EQ(g.id, "gesture_1");
    EXPECT_EQ(g.scope, "hand");
    ASSERT_TRUE(g.affiliate.has_value());
    EXPECT_EQ(g.affiliate->onset, "t1");
    EXPECT_EQ(g.affiliate->end, "t2");
    EXPECT_EQ(g.affiliate->focus, "there");
    const Constraint& par = g.constraints.at(0);
    EXPECT_EQ(par.type, ConstraintType::kParallel);
    ASSERT_EQ(par.children.size(), 4u);
    EXPECT_EQ(*par.children[0].slot, Slot::kHandShape);
    const auto& hand = std::get<HandShape>(par.children[0].value->data);
    EXPECT_EQ(hand.basic, "BSflat");
    EXPECT_EQ(hand.modifiers, (std::vector<std::vector<std::string>>{{"FBround", "all", "o"}}));
    EXPECT_EQ(*par.children[1].slot, Slot::kExtFingerOrientation);
    EXPECT_EQ(std::get<Direction>(par.children[1].value->data).unit_B,
              Eigen::Vector3d(1, 0, 0));  // away
    EXPECT_EQ(*par.children[2].slot, Slot::kPalmOrientation);
    EXPECT_EQ(std::get<PalmOrientation>(par.children[2].value->data).normal.unit_B,
              Eigen::Vector3d(0, -1, 0));  // right
    EXPECT_EQ(*par.children[3].slot, Slot::kHandLocation);
    const auto& loc = std::get<Location>(par.children[3].value->data);
    EXPECT_EQ(loc.height, "LocShoulder");
    EXPECT_EQ(loc.lateral, "LocCenterLeft");
    EXPECT_EQ(loc.distance, "LocStretched");
    EXPECT_EQ(par.children[3].value->where.line, 16);
  }
}

TEST(MurmlDialects, AceSpeechMarkersChunkbordersAndFocusIds) {
  const std::string xml =
      ace("<static slot=\"HandShape\" value=\"BSfist\"/>",
          "<affiliate onset=\"a\" end=\"c\" focus=\"b\"/>",
          "<specification>  Hello <time id=\"a\"/>big\n  <time id=\"b\" chunkborder=\"true\"/> "
          "world! <time id=\"c\"/> Next.</specification>");
  const ParseResult r = parse(xml, "t.murml");
  const Speech& s = doc(r).utterances[0].speech.at(0);
  EXPECT_EQ(s.text, "Hello big world! Next.");
  EXPECT_EQ(s.words, (std::vector<std::string>{"Hello", "big", "world", "Next"}));
  ASSERT_EQ(s.markers.size(), 3u);
  EXPECT_FALSE(s.markers[0].chunkborder);
  EXPECT_TRUE(s.markers[1].chunkborder);
  EXPECT_EQ(s.text.substr(s.markers[1].offset, 6), "world!");
  EXPECT_EQ(s.markers[2].word_index, 3u);
}

TEST(MurmlDialects, BmlEmbeddingMurmlDescription) {
  const std::string xml = R"(<?xml version="1.0"?>
<bml xmlns="http://www.bml-initiative.org/bml/bml-1.0" id="bml1" characterId="robot"
     xmlns:bmlt="http://hmi.ewi.utwente.nl/bmlt">
  <speech id="s1"><text>The bathroom is <sync id="t1"/> over there. <sync id="t2"/></text></speech>
  <bmlt:murmlgesture id="g1" strokeStart="s1:t1" strokeEnd="s1:t2 + 0.2" start="0.5">
    <murml-description xmlns="http://www.techfak.uni-bielefeld.de/ags/soa/murml">
      <parallel>
        <static slot="HandShape" value="BSifinger"/>
        <static slot="ExtFingerOrientation" value="DirAL"/>
      </parallel>
    </murml-description>
  </bmlt:murmlgesture>
  <gaze id="gz" target="listener" start="g1:start"/>
</bml>)";
  const ParseResult r = parse(xml, "b.bml");
  ASSERT_TRUE(r.ok()) << all(r);
  EXPECT_EQ(r.warningCount(), 0) << all(r);  // <gaze> is realised (issue 22 item 2)
  const Document& d = doc(r);
  EXPECT_EQ(d.dialect, Dialect::kBml);
  EXPECT_EQ(d.bml_id, "bml1");
  const Utterance& u = d.utterances.at(0);
  EXPECT_EQ(u.speech.at(0).id, "s1");
  EXPECT_EQ(u.speech[0].text, "The bathroom is over there.");
  const Gesture& g = u.gestures.at(0);
  EXPECT_EQ(g.id, "g1");
  EXPECT_EQ(g.bml_sync.at("strokeStart").id, "s1:t1");
  EXPECT_EQ(g.bml_sync.at("strokeEnd").id, "s1:t2");
  EXPECT_DOUBLE_EQ(g.bml_sync.at("strokeEnd").offset_s, 0.2);
  EXPECT_DOUBLE_EQ(*g.bml_sync.at("start").seconds, 0.5);
  EXPECT_EQ(g.constraints.at(0).children.size(), 2u);
  EXPECT_NE(toJson(d, r.diagnostics).find("\"strokeStart\": {\"id\": \"s1:t1\"}"),
            std::string::npos);
  // The gaze turns the head to its named target, a placeholder bound as $places are.
  ASSERT_EQ(u.gestures.size(), 2u);
  const Gesture& gz = u.gestures[1];
  EXPECT_EQ(gz.id, "gz");
  EXPECT_EQ(gz.scope, "head");
  ASSERT_EQ(gz.constraints.size(), 1u);
  EXPECT_EQ(gz.constraints[0].slot, Slot::kGazeDirection);
  EXPECT_TRUE(gz.constraints[0].point_to);
  EXPECT_EQ(gz.constraints[0].value->text, "$listener");
  EXPECT_EQ(gz.bml_sync.at("start").id, "g1:start");
}

TEST(MurmlDialects, BmlSyncReferencesAreChecked) {
  const std::string head =
      R"(<bml id="b"><speech id="s1"><text>a <sync id="t1"/> b</text></speech>)";
  const std::string gest =
      R"(<murml-description xmlns="http://www.techfak.uni-bielefeld.de/ags/soa/murml"><static slot="HandShape" value="BSfist"/></murml-description></murmlgesture></bml>)";
  expectOneError(head + R"(<murmlgesture id="g" stroke="s1:t9">)" + gest,
                 "t.murml:1:91: error: 's1:t9': speech 's1' has no <sync id=\"t9\"> (known: t1) "
                 "[/bml/murmlgesture/@stroke]");
  expectErrorContaining(head + R"(<murmlgesture id="g" stroke="x:start">)" + gest,
                        "names no behaviour");
  expectErrorContaining(head + R"(<murmlgesture id="g" stroke="s1:t1 + x">)" + gest,
                        "expected seconds or a reference");
  // Ids may contain '-'; only a spaced sign starts an offset.
  const ParseResult dash =
      parse(R"(<bml id="b"><speech id="s-1"><text>a <sync id="t-1"/> b</text></speech>)"
            R"(<murmlgesture id="g" stroke="s-1:t-1 - 0.25">)" +
                gest,
            "t");
  ASSERT_TRUE(dash.ok()) << all(dash);
  EXPECT_EQ(dash.document->utterances[0].gestures[0].bml_sync.at("stroke").id, "s-1:t-1");
  EXPECT_DOUBLE_EQ(dash.document->utterances[0].gestures[0].bml_sync.at("stroke").offset_s, -0.25);
  expectErrorContaining(head + R"(<murmlgesture id="g" stroke="s1">)" + gest,
                        "expected seconds or a reference");
  expectErrorContaining(head + R"(<murmlgesture id="g" stroke="g:wobble">)" + gest,
                        "not a BML sync point");
  expectErrorContaining(head + R"(<murmlgesture id="g"></murmlgesture></bml>)",
                        "lacks <murml-description>");
  expectErrorContaining(R"(<bml><speech id="s"><text>x</text></speech></bml>)",
                        "lacks the required attribute 'id'");
  expectErrorContaining(R"(<bml id="b"><speech id="s"></speech></bml>)", "<speech> lacks <text>");
  expectErrorContaining(R"(<bml id="b"><dance id="d"/></bml>)", "unknown element <dance> in <bml>");
}

TEST(MurmlDialects, MurmlDescriptionOutsideItsNamespaceWarns) {
  const ParseResult r = parse(
      "<murml-description><static slot=\"HandShape\" value=\"BSflat\"/></murml-description>", "t");
  ASSERT_TRUE(r.ok()) << all(r);
  ASSERT_EQ(r.warningCount(), 1);
  EXPECT_NE(r.diagnostics[0].message.find("namespace"), std::string::npos);
}

TEST(MurmlErrors, NotWellFormedXml) {
  expectOneError("<definition>\n  <utterance>\n</definition>",
                 "t.murml:3:14: error: not well-formed XML: Opening and ending tag mismatch: "
                 "utterance line 2 and definition");
  expectErrorContaining("", "empty input");
  expectErrorContaining("just text", "not well-formed XML");
  expectErrorContaining("<a x='1' x='2'/>", "not well-formed XML");
}

TEST(MurmlErrors, UnknownElementsNameTheirPathAndWhatWasExpected) {
  expectOneError(
      "<definition>\n<utterance>\n<behaviorspec>\n<gesture id=\"g\"><timing onset=\"0\" "
      "end=\"1\"/>\n"
      "<constraints><parallel>\n  <static slot=\"HandShape\" value=\"BSflat\"/>\n  <stattic "
      "slot=\"x\"/>\n"
      "</parallel></constraints></gesture></behaviorspec></utterance></definition>",
      "t.murml:7:3: error: unknown element <stattic> in <parallel>; expected <parallel>, "
      "<sequence>, "
      "<symmetrical>, <static>, <dynamic> "
      "[/definition/utterance/behaviorspec/gesture/constraints/parallel/stattic]");
  expectErrorContaining(
      "<root/>", "expected <definition> (ACE utterance), <murml-description>, <bml> or <gestures>");
  expectErrorContaining(
      "<definition><utterance><speech/></utterance></definition>",
      "unknown element <speech> in <utterance>; expected <specification>, <behaviorspec>");
  expectErrorContaining(ace("<static slot=\"HandShape\" value=\"BSflat\"><x/></static>"),
                        "<static> takes no child elements");
  expectErrorContaining(
      ace("<dynamic slot=\"HandLocation\"><dynamicElement><val/></dynamicElement></dynamic>"),
      "unknown element <val> in <dynamicElement>; expected <value>");
  expectErrorContaining(ace("<static slot=\"HandShape\" value=\"BSflat\"/>",
                            "<timing onset=\"0\" end=\"1\"/><when/>"),
                        "unknown element <when> in <gesture>");
  expectErrorContaining(
      "<definition><utterance><specification>a <pause/> b</specification></utterance></definition>",
      "unknown element <pause> in <specification>; expected <time>");
}

TEST(MurmlErrors, MissingRequiredAttributes) {
  expectOneError(
      ace("<static value=\"BSflat\"/>"),
      "t.murml:1:94: error: <static> lacks the required attribute 'slot' (HandShape, HandLocation, "
      "PalmOrientation, ExtFingerOrientation, GazeDirection or Neck) "
      "[/definition/utterance/behaviorspec/gesture/constraints/static]");
  expectErrorContaining(ace("<static slot=\"HandShape\"/>"),
                        "lacks the required attribute 'value'");
  expectErrorContaining(
      ace("<static slot=\"HandShape\" value=\"BSflat\"/>", "<timing onset=\"1\"/>"),
      "<timing> lacks the required attribute 'end'");
  expectErrorContaining(
      ace("<static slot=\"HandShape\" value=\"BSflat\"/>", "<affiliate end=\"t\"/>"),
      "<affiliate> lacks the required attribute 'onset'");
  expectErrorContaining(ace("<symmetrical symmetry=\"SymMS\"><static slot=\"HandShape\" "
                            "value=\"BSflat\"/></symmetrical>"),
                        "<symmetrical> lacks the required attribute 'dominant'");
  expectErrorContaining(ace("<symmetrical dominant=\"right_arm\"><static slot=\"HandShape\" "
                            "value=\"BSflat\"/></symmetrical>"),
                        "<symmetrical> lacks the required attribute 'symmetry'");
  expectErrorContaining(ace("<dynamic slot=\"HandLocation\"><dynamicElement><value "
                            "name=\"LocHip\"/></dynamicElement></dynamic>"),
                        "<value> lacks the required attribute 'type'");
  expectErrorContaining(ace("<dynamic slot=\"HandLocation\"><dynamicElement><value "
                            "type=\"start\"/></dynamicElement></dynamic>"),
                        "<value> lacks the required attribute 'name'");
  expectErrorContaining(ace("<dynamic><dynamicElement><value type=\"start\" "
                            "name=\"LocHip\"/></dynamicElement></dynamic>"),
                        "<dynamic> with <dynamicElement>s lacks the required attribute 'slot'");
  expectErrorContaining(
      "<definition><utterance><behaviorspec><gesture><constraints><static slot=\"HandShape\" "
      "value=\"BSflat\"/></constraints></gesture></behaviorspec></utterance></definition>",
      "<gesture> lacks the required attribute 'id'");
  expectErrorContaining(
      "<definition><utterance><specification>a <time/></specification></utterance></definition>",
      "<time> lacks the required attribute 'id'");
  expectErrorContaining(ace("<dynamic><keyframing><phase><frame><posture>(a 1 "
                            "0)</posture></frame></phase></keyframing></dynamic>"),
                        "<frame> lacks the required attribute 'ftime'");
}

TEST(MurmlErrors, AffiliatesNamingUnknownTimeIds) {
  const std::string spec =
      "<specification>The bathroom is <time id=\"t1\"/> over there. <time "
      "id=\"t2\"/></specification>";
  const std::string shape = "<static slot=\"HandShape\" value=\"BSflat\"/>";
  expectOneError(
      ace(shape, "<affiliate onset=\"t1\" end=\"t3\"/>", spec),
      "t.murml:1:166: error: affiliate end 't3' names no <time id> of the speech (known: t1, t2) "
      "[/definition/utterance/behaviorspec/gesture/affiliate/@end]");
  expectErrorContaining(ace(shape, "<affiliate onset=\"tx\"/>", spec),
                        "affiliate onset 'tx' names no <time id>");
  expectErrorContaining(ace(shape, "<affiliate onset=\"t2\" end=\"t1\"/>", spec),
                        "stands before its onset");
  expectErrorContaining(ace(shape, "<affiliate onset=\"t1\" focus=\"kitchen\"/>", spec),
                        "focus 'kitchen' names neither a time id nor a word");
  expectErrorContaining(ace(shape, "<affiliate onset=\"t1\"/>"),
                        "the utterance has no <specification>");
  // A focus word matches case-insensitively, a focus time id too.
  EXPECT_TRUE(parse(ace(shape, "<affiliate onset=\"t1\" focus=\"THERE\"/>", spec), "t").ok());
  EXPECT_TRUE(parse(ace(shape, "<affiliate onset=\"t1\" focus=\"t2\"/>", spec), "t").ok());
  expectErrorContaining(
      ace("<parallel start=\"t9\">" + shape + "</parallel>", "<affiliate onset=\"t1\"/>", spec),
      "time 't9' names no time marker");
  EXPECT_TRUE(parse(ace("<parallel start=\"t1\" end=\"0.5\">" + shape + "</parallel>",
                        "<affiliate onset=\"t1\"/>", spec),
                    "t")
                  .ok());
  expectErrorContaining(
      "<definition><utterance><specification>a <time id=\"x\"/> <time id=\"x\"/></specification>"
      "</utterance></definition>",
      "duplicate marker id 'x'");
  expectErrorContaining(
      "<definition><utterance><specification>a <time id=\"x\" chunkborder=\"yes\"/></specification>"
      "</utterance></definition>",
      "chunkborder='yes': expected \"true\" or \"false\"");
}

TEST(MurmlErrors, UnparseableValues) {
  expectOneError(
      ace("\n<static slot=\"HandLocation\"\n        value=\"LocNear LocHip\"/>"),
      "t.murml:3:9: error: bad location 'LocNear LocHip': a location starts with its height "
      "(LocAboveHead, LocHead, LocForehead, LocEyes, LocNose, LocMouth, LocChin, LocNeck, "
      "LocShoulder, "
      "LocUpperChest, LocChest, LocLowerChest, LocStomach, LocAbdomen, LocBelt, LocHip, "
      "LocBelowHip), got "
      "'LocNear' [/definition/utterance/behaviorspec/gesture/constraints/static/@value]");
  expectErrorContaining(ace("<static slot=\"ExtFingerOrientation\" value=\"DirQ\"/>"),
                        "unknown direction letter 'Q'");
  expectErrorContaining(ace("<static slot=\"Wrist\" value=\"DirA\"/>"),
                        "slot='Wrist': expected HandShape");
  expectErrorContaining(ace("<static slot=\"GazeDirection\" value=\"DirA\" mode=\"lookAt\"/>"),
                        "expected \"pointTo\"");
  expectErrorContaining(
      ace("<static slot=\"HandShape\" value=\"BSflat\"/>", "<timing onset=\"soon\" end=\"2\"/>"),
      "attribute 'onset' = 'soon': expected the stroke onset in seconds");
  expectErrorContaining(
      ace("<static slot=\"HandShape\" value=\"BSflat\"/>", "<timing onset=\"3\" end=\"2\"/>"),
      "0 <= onset <= end");
  expectErrorContaining(ace("<symmetrical dominant=\"middle\" symmetry=\"Sym\"><static "
                            "slot=\"HandShape\" value=\"BSflat\"/></symmetrical>"),
                        "dominant='middle'");
  expectErrorContaining(ace("<symmetrical dominant=\"left_arm\" symmetry=\"SymMX\"><static "
                            "slot=\"HandShape\" value=\"BSflat\"/></symmetrical>"),
                        "symmetry='SymMX'");
  expectErrorContaining(ace("<symmetrical dominant=\"left_arm\" symmetry=\"Sym\" center=\"0 "
                            "0\"><static slot=\"HandShape\" value=\"BSflat\"/></symmetrical>"),
                        "expected 3 numbers");
  expectErrorContaining(ace("<dynamic slot=\"HandLocation\"><dynamicElement type=\"spiral\"><value "
                            "type=\"start\" name=\"LocHip\"/></dynamicElement></dynamic>"),
                        "type='spiral': expected linear, curve, chop or via");
  expectErrorContaining(ace("<dynamic slot=\"HandLocation\"><dynamicElement><value type=\"speed\" "
                            "name=\"1\"/></dynamicElement></dynamic>"),
                        "value type 'speed'");
  expectErrorContaining(ace("<dynamic slot=\"HandLocation\"><dynamicElement type=\"curve\"><value "
                            "type=\"shape\" name=\"Round\"/></dynamicElement></dynamic>"),
                        "expected a curve shape");
  expectErrorContaining(
      ace("<dynamic slot=\"HandLocation\"><dynamicElement><value type=\"start\" "
          "name=\"LocHip\"/><value type=\"start\" name=\"LocHip\"/></dynamicElement></dynamic>"),
      "duplicate value of type 'start'");
  expectErrorContaining(ace("<dynamic slot=\"HandLocation\"><dynamicElement><value "
                            "type=\"distance\" name=\"far\"/></dynamicElement></dynamic>"),
                        "bad distance 'far'");
  const std::string kf = "<dynamic><keyframing><phase><frame ftime=\"1\"><posture>";
  const std::string kf_end = "</posture></frame></phase></keyframing></dynamic>";
  expectErrorContaining(ace(kf + "Humanoid (r_elbow 3 0 53)" + kf_end),
                        "declares 3 DOF but gives 2 values");
  expectErrorContaining(ace(kf + "Humanoid (r_elbow 3 0 x 0)" + kf_end),
                        "'x' is not an angle in degrees");
  // Numbers strtod reads but no joint can take: rejected here, before the motor planner.
  for (const char* bad : {"nan", "NaN", "inf", "-inf", "1e400"})
    expectErrorContaining(ace(kf + "Humanoid (r_elbow 3 0 " + bad + " 0)" + kf_end),
                          "'" + std::string(bad) + "' is not an angle in degrees");
  expectErrorContaining(ace(kf + "Humanoid (r_elbow 3 0 1 0" + kf_end), "unclosed '('");
  expectErrorContaining(ace(kf + "Humanoid (r_elbow 0)" + kf_end), "expected a DOF count");
  expectErrorContaining(ace(kf + "Humanoid" + kf_end), "names no joint");
  expectErrorContaining(
      ace("<dynamic><keyframing easeturningpoint=\"2\"><phase><frame ftime=\"1\"><posture>(a 1 0)"
          "</posture></frame></phase></keyframing></dynamic>"),
      "easeturningpoint must lie in [0, 1]");
  expectErrorContaining(
      ace("<dynamic><keyframing><phase><frame ftime=\"2\"><posture>(a 1 0)</posture></frame>"
          "<frame ftime=\"1\"><posture>(a 1 0)</posture></frame></phase></keyframing></dynamic>"),
      "frame times must not decrease");
}

TEST(MurmlErrors, EmptyContainers) {
  expectErrorContaining(ace(""), "<constraints> is empty");
  expectErrorContaining(ace("<dynamic slot=\"HandShape\"/>"), "<dynamic> is empty");
  expectErrorContaining(ace("<dynamic slot=\"HandShape\"><dynamicElement/></dynamic>"),
                        "holds no <value>");
  expectErrorContaining("<definition/>", "<definition> holds no <utterance>");
  expectErrorContaining(
      "<definition><utterance><behaviorspec><gesture "
      "id=\"g\"/></behaviorspec></utterance></definition>",
      "<gesture> lacks <constraints>");
  expectErrorContaining(ace("<dynamic><keyframing/></dynamic>"), "<keyframing> holds no <phase>");
}

TEST(MurmlWarnings, UnknownSymbolsFallBackAndParse) {
  const ParseResult r = parse(
      ace("<parallel>\n<static slot=\"HandShape\" value=\"BSclaw\"/>\n"
          "<static slot=\"HandLocation\" value=\"LocKnee LocCCenter LocNorm\" weight=\"2\"/>\n"
          "<static slot=\"HandShape\" value=\"BSflat\" mode=\"pointTo\"/>\n</parallel>"),
      "w.murml");
  ASSERT_TRUE(r.ok()) << all(r);
  ASSERT_EQ(r.warningCount(), 4) << all(r);
  EXPECT_EQ(
      r.diagnostics[0].str(),
      "w.murml:2:26: warning: unknown basic hand shape 'BSclaw'; the robot uses the open hand "
      "[/definition/utterance/behaviorspec/gesture/constraints/parallel/static[1]/@value]");
  EXPECT_NE(all(r).find("attribute 'weight' of <static> is not used; ignored"), std::string::npos);
  EXPECT_NE(all(r).find("using LocChest"), std::string::npos);
  EXPECT_NE(all(r).find("pointTo\" has no meaning for slot HandShape"), std::string::npos);
}

TEST(MurmlSecurity, NoExternalEntitiesNoDtdNoEntityExpansion) {
  // External entity (XXE): never read, the document is refused.
  const std::string xxe =
      "<?xml version=\"1.0\"?>\n<!DOCTYPE definition [<!ENTITY x SYSTEM \"file:///etc/passwd\">]>\n"
      "<definition><utterance><specification>&x;</specification></utterance></definition>";
  const ParseResult r1 = parse(xxe, "x.murml");
  EXPECT_FALSE(r1.ok());
  EXPECT_EQ(all(r1).find("root:"), std::string::npos);
  EXPECT_NE(all(r1).find("entity declarations are not accepted"), std::string::npos) << all(r1);
  // Billion laughs: refused (libxml2's amplification guard or our entity rule), no blow-up.
  std::string lol;
  lol = "<?xml version=\"1.0\"?>\n<!DOCTYPE definition [<!ENTITY a \"aaaaaaaaaa\">";
  char prev = 'a';
  for (char c = 'b'; c <= 'k'; ++c, ++prev) {
    lol += std::string("<!ENTITY ") + c + " \"";
    for (int i = 0; i < 10; ++i) lol += std::string("&") + prev + ";";
    lol += "\">";
  }
  lol += "]>\n<definition a=\"&k;\"><utterance/></definition>";
  const ParseResult r2 = parse(lol, "lol.murml");
  EXPECT_FALSE(r2.ok());
  // The external DTD of the corpus files is not loaded (it does not exist; parsing still works).
  const ParseResult r3 = parse(
      "<?xml version=\"1.0\" standalone=\"no\"?>\n<!DOCTYPE definition SYSTEM "
      "\"http://127.0.0.1:9/utterances.dtd\">\n" +
          ace("<static slot=\"HandShape\" value=\"BSflat\"/>"),
      "d.murml");
  EXPECT_TRUE(r3.ok()) << all(r3);
  // Entity references to undeclared entities are errors, not lookups.
  EXPECT_FALSE(parse("<definition>&undeclared;</definition>", "u").ok());
}

TEST(MurmlSecurity, SizeAndDepthLimits) {
  ParseOptions small;
  small.max_bytes = 100;
  const ParseResult big = parse(std::string(101, ' '), "big", small);
  ASSERT_EQ(big.errorCount(), 1);
  EXPECT_NE(big.diagnostics[0].message.find("the limit is 100"), std::string::npos);
  std::string deep;
  for (int i = 0; i < 60; ++i) deep += "<parallel>";
  deep += "<static slot=\"HandShape\" value=\"BSflat\"/>";
  for (int i = 0; i < 60; ++i) deep += "</parallel>";
  expectErrorContaining(ace(deep), "elements nest deeper than 48 levels");
  std::string hostile;  // deeper than libxml2's own limit: refused, no stack overflow
  for (int i = 0; i < 100000; ++i) hostile += "<a>";
  EXPECT_FALSE(parse(hostile, "h").ok());
  const ParseResult missing = parseFile("/nonexistent/file.murml");
  ASSERT_EQ(missing.errorCount(), 1);
  EXPECT_NE(missing.diagnostics[0].str().find("cannot open"), std::string::npos);
}

TEST(MurmlBind, PlaceholdersAreBoundByTheCaller) {
  ParseResult r = parseFile((kCorpus / "gestures_Pnt-LocDir.xml").string());
  ASSERT_TRUE(r.ok()) << all(r);
  Document d = *r.document;
  auto diags = bind(d, {{"refloc", "LocShoulder LocRight LocFar"}});
  ASSERT_EQ(diags.size(), 1u);  // $refdir unbound
  EXPECT_NE(diags[0].str().find("placeholder '$refdir' is not bound"), std::string::npos);
  EXPECT_NE(diags[0].str().find("gestures_Pnt-LocDir.xml:5:"), std::string::npos) << diags[0].str();
  const Constraint& par = d.utterances[0].gestures[0].constraints[0];
  EXPECT_EQ(std::get<Location>(par.children[2].value->data).lateral, "LocRight");
  EXPECT_EQ(std::get<Location>(par.children[3].value->data).distance, "LocFar");
  diags = bind(d, {{"refdir", "DirAR"}});
  EXPECT_TRUE(diags.empty());
  EXPECT_EQ(std::get<Direction>(par.children[1].value->data).symbol, "DirAR");
  Document d2 = *r.document;
  diags = bind(d2, {{"refdir", "LocHip"}, {"refloc", "$other"}});
  ASSERT_EQ(diags.size(), 3u);
  EXPECT_NE(diags[0].message.find("is not a direction"), std::string::npos);
  EXPECT_NE(diags[1].message.find("a placeholder cannot bind another"), std::string::npos);
}

TEST(MurmlDump, JsonIsParsableAndHoldsTypedValues) {
  const ParseResult r = parseFile((kExamples / "bathroom.murml").string());
  const std::string j = toJson(doc(r), r.diagnostics);
  const json::Value v = json::parse(j, "dump");
  EXPECT_EQ(v.at("dialect").asString(), "ace-utterance");
  EXPECT_EQ(v.at("utterances").asArray().at(0).at("gestures").asArray().at(0).at("id").asString(),
            "gesture_1");
  EXPECT_NE(j.find("\"lateral\": \"LocCenterLeft\""), std::string::npos) << j;
  EXPECT_NE(j.find("\"unit\": [1, 0, 0]"), std::string::npos);
  EXPECT_NE(j.find("\"focus\": \"there\""), std::string::npos);
  // Strings are escaped.
  const ParseResult q = parse(ace("<static slot=\"Neck\" value=\"a&quot;b\\c\"/>"), "q\"x");
  ASSERT_TRUE(q.ok()) << all(q);
  EXPECT_NE(toJson(*q.document, q.diagnostics).find("\"text\": \"a\\\"b\\\\c\""),
            std::string::npos);
}

// Issue 22 item 4: what `plan` would reject for the file's own sake, the parser rejects, at the
// element's position (a movement of the hand without a path).
TEST(MurmlParser, AMovementWithoutAPathIsAParseError) {
  const auto dyn = [](const std::string& type, const std::string& values) {
    return ace("<dynamic slot=\"HandLocation\"><dynamicElement type=\"" + type + "\">" + values +
               "</dynamicElement></dynamic>");
  };
  const std::string start = "<value type=\"start\" name=\"LocChest LocCenterRight LocNorm\"/>";
  expectOneError(dyn("linear", start + "<value type=\"direction\" name=\"DirU\"/>"),
                 "t.murml:1:123: error: a linear movement needs an end, or a direction and a "
                 "distance [/definition/utterance/behaviorspec/gesture/constraints/dynamic/"
                 "dynamicElement]");
  expectErrorContaining(dyn("curve", start), "a curve needs an end location");
  expectErrorContaining(dyn("via", start), "a via movement needs via points or an end");
  // With what they need, they parse.
  for (const auto& ok :
       {dyn("linear", start + "<value type=\"direction\" name=\"DirU\"/><value type=\"distance\" "
                              "name=\"20\"/>"),
        dyn("curve", start + "<value type=\"end\" name=\"LocChest LocCenterLeft LocNorm\"/>"),
        dyn("via", start + "<value type=\"via\" name=\"LocChest LocCenterLeft LocNorm\"/>")}) {
    const ParseResult r = parse(ok, "t.murml");
    EXPECT_TRUE(r.ok()) << all(r);
  }
}

// Issue 22 item 5: times, durations, distances, counts have bounds, each an error at its place.
TEST(MurmlParser, ValuesBeyondTheirBoundsAreErrorsAtTheirPlace) {
  const std::string posture =
      "<parallel><static slot=\"HandLocation\" value=\"LocChest LocCenterRight LocNorm\"/>"
      "</parallel>";
  // The two that once ran away: 15 GB of plan, a million simulated seconds.
  expectErrorContaining(ace(posture, "<timing onset=\"1\" end=\"1e300\"/>"),
                        "t.murml:1:72: error: <timing> end 1e+300 s: an utterance lasts at most "
                        "600 s");
  expectErrorContaining(ace(posture, "<timing onset=\"1\" end=\"1000000\"/>"),
                        "<timing> end 1e+06 s: an utterance lasts at most 600 s");
  expectErrorContaining(ace(posture, "<timing onset=\"1\" end=\"120\"/>"),
                        "<timing> spans 119 s: a gesture lasts at most 60 s");
  EXPECT_TRUE(parse(ace(posture, "<timing onset=\"500\" end=\"559\"/>"), "t.murml").ok());
  // Parallel/sequence times.
  expectErrorContaining(ace("<parallel start=\"1e9\">" + posture + "</parallel>"),
                        "'start' = 1e+09 s: expected a time in [0, 600] s");
  // A movement's distance and a location given as numbers.
  expectErrorContaining(
      ace("<dynamic slot=\"HandLocation\"><dynamicElement type=\"linear\"><value type=\"start\" "
          "name=\"LocChest LocCenterRight LocNorm\"/><value type=\"direction\" name=\"DirU\"/>"
          "<value type=\"distance\" name=\"1e6\"/></dynamicElement></dynamic>"),
      "a movement's distance is at most 500 cm");
  expectErrorContaining(ace("<static slot=\"HandLocation\" value=\"1e9 0 0\"/>"),
                        "a location's coordinates lie within 100000 cm of the body");
  EXPECT_TRUE(parse(ace("<static slot=\"GazeDirection\" value=\"1000 0 0\" mode=\"pointTo\" "
                        "scope=\"head\"/>"),
                    "t.murml")
                  .ok());
  expectErrorContaining(
      ace("<dynamic slot=\"HandLocation\"><dynamicElement type=\"curve\"><value type=\"start\" "
          "name=\"LocChest LocCenterRight LocNorm\"/><value type=\"end\" name=\"LocChest "
          "LocCenterLeft LocNorm\"/><value type=\"extent\" name=\"1e300\"/></dynamicElement>"
          "</dynamic>"),
      "lies within ±500");
  // Keyframe times and spans.
  const auto frames = [](const std::string& times) {
    std::string f;
    std::istringstream in(times);
    for (std::string t; in >> t;)
      f += "<frame ftime=\"" + t + "\"><posture>Humanoid (r_shoulder 3 0 0 0)</posture></frame>";
    return "<definition><utterance><behaviorspec><gesture id=\"g\"><timing onset=\"1\" "
           "end=\"2\"/><constraints><dynamic><keyframing><phase>" +
           f +
           "</phase></keyframing></dynamic></constraints></gesture></behaviorspec>"
           "</utterance></definition>";
  };
  expectErrorContaining(frames("0 1e300"), "ftime 1e+300 s: expected a time in [-60, 600] s");
  expectErrorContaining(frames("0 30 90 100"), "the keyframing spans 90 s here");
  EXPECT_TRUE(parse(frames("0 30 59"), "t.murml").ok()) << all(parse(frames("0 30 59"), "t.murml"));
  // BML sync times and offsets.
  const auto bml = [](const std::string& stroke) {
    return "<bml id=\"b\"><speech id=\"s1\"><text>Look <sync id=\"t1\"/> here.</text></speech>"
           "<murmlgesture id=\"g1\" stroke=\"" +
           stroke +
           "\"><murml-description><parallel><static slot=\"HandLocation\" value=\"LocChest "
           "LocCenterRight LocNorm\"/></parallel></murml-description></murmlgesture></bml>";
  };
  expectErrorContaining(bml("1e300"), "'stroke' = 1e+300 s: expected a time in [0, 600] s");
  expectErrorContaining(bml("s1:t1 + 1e300"), "'stroke': offset 1e+300 s: expected at most 600 s");
  EXPECT_TRUE(parse(bml("s1:t1 + 0.5"), "t.murml").ok());
  // Counts: words of one utterance, gestures of one utterance.
  std::string words;
  for (int i = 0; i < 4501; ++i) words += "word ";
  expectErrorContaining(ace(posture, "<timing onset=\"1\" end=\"2\"/>",
                            "<specification>" + words + "</specification>"),
                        "the speech has 4501 words; at most 4500");
  std::string many = "<definition><utterance>";
  for (int i = 0; i < 601; ++i)
    many += "<behaviorspec><gesture id=\"g" + std::to_string(i) +
            "\"><timing onset=\"1\" end=\"2\"/><constraints>" + posture +
            "</constraints></gesture></behaviorspec>";
  many += "</utterance></definition>";
  expectErrorContaining(many, "an utterance holds at most 600 gestures");
}

}  // namespace
}  // namespace coverbal::murml
