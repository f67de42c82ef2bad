// Report writers: the SVG chart is well-formed XML (parsed with libxml2) with the bars, error
// bars, axes and legend it promises; tables carry the paper's notation; CSV output re-reads.
#include "host/study/report.hpp"

#include <gtest/gtest.h>
#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xpath.h>
#include <libxml/xpathInternals.h>

#include <array>
#include <cmath>
#include <memory>
#include <string>

#include "host/study/csv.hpp"

namespace coverbal::study {
namespace {

const char* kFixture = "tests/host/study/fixtures/responses.csv";

Analysis fixtureAnalysis() {
  return analyze(readResponses(parseCsvFile(kFixture)));
}

struct XmlDoc {
  xmlDocPtr doc = nullptr;
  ~XmlDoc() { xmlFreeDoc(doc); }
};

// Number of nodes an XPath (with prefix s for the SVG namespace) selects.
int count(xmlDocPtr doc, const char* xpath) {
  std::unique_ptr<xmlXPathContext, decltype(&xmlXPathFreeContext)> ctx(xmlXPathNewContext(doc),
                                                                       xmlXPathFreeContext);
  xmlXPathRegisterNs(ctx.get(), BAD_CAST "s", BAD_CAST "http://www.w3.org/2000/svg");
  std::unique_ptr<xmlXPathObject, decltype(&xmlXPathFreeObject)> r(
      xmlXPathEvalExpression(BAD_CAST xpath, ctx.get()), xmlXPathFreeObject);
  if (!r || !r->nodesetval) return 0;
  return r->nodesetval->nodeNr;
}

XmlDoc parseStrict(const std::string& svg) {
  XmlDoc d;
  d.doc = xmlReadMemory(svg.data(), static_cast<int>(svg.size()), "chart.svg", nullptr,
                        XML_PARSE_NONET | XML_PARSE_NOERROR | XML_PARSE_NOWARNING);
  return d;
}

TEST(StudyReport, BarChartIsWellFormedSvg) {
  const Analysis an = fixtureAnalysis();
  const auto items = defaultChartItems(an);
  ASSERT_EQ(items.size(), 8u);  // the eight perception items, not the presentation items
  EXPECT_EQ(items.front(), "sympathetic");
  EXPECT_EQ(items.back(), "fun-loving");
  const XmlDoc d = parseStrict(barChartSvg(an, items));
  ASSERT_NE(d.doc, nullptr);
  const xmlNode* root = xmlDocGetRootElement(d.doc);
  ASSERT_NE(root, nullptr);
  EXPECT_STREQ(reinterpret_cast<const char*>(root->name), "svg");
  EXPECT_EQ(count(d.doc, "//s:rect[@class='bar']"), 24);  // 8 items × 3 conditions
  EXPECT_EQ(count(d.doc, "//s:path[@class='error-bar']"), 24);
  EXPECT_EQ(count(d.doc, "//s:g[@id='legend']/s:text"), 3);
  EXPECT_EQ(count(d.doc, "//s:text[@id='x-label']"), 1);
  EXPECT_EQ(count(d.doc, "//s:text[@id='y-label']"), 1);
  EXPECT_EQ(count(d.doc, "//s:g[@id='y-ticks']/s:text"), 5);
  EXPECT_EQ(count(d.doc, "//s:text[@class='x-tick'][.='communicative']"), 1);
}

TEST(StudyReport, ChartEscapesNamesAndSkipsMissingGroups) {
  const auto s =
      readSummaries(parseCsv("item,condition,mean,sd,n\n\"fun & <games>\",2,3.1,0.9,20\n"
                             "\"fun & <games>\",3,2.9,1.1,20\n",
                             "s.csv"));
  const Analysis an = analyze(s);
  const XmlDoc d = parseStrict(barChartSvg(an, {"fun & <games>"}));
  ASSERT_NE(d.doc, nullptr);
  EXPECT_EQ(count(d.doc, "//s:rect[@class='bar']"), 2);
  EXPECT_EQ(count(d.doc, "//s:text[@class='x-tick'][.='fun & <games>']"), 1);
  EXPECT_THROW(barChartSvg(an, {"nope"}), std::invalid_argument);
}

TEST(StudyReport, TablesUseThePapersNotation) {
  const Analysis an = fixtureAnalysis();
  const std::string md = formatMarkdown(an);
  EXPECT_NE(md.find("| sympathetic | 3.65 (0.67) | 3.85 (0.81) | 4.50 (0.51) |"), std::string::npos)
      << md;
  EXPECT_NE(md.find("| gesture_speed | — | 3.30 (0.98) | 2.90 (1.02) |"), std::string::npos);
  EXPECT_NE(md.find("| sympathetic | 1–3 | Student | t(38) = -4.50 | < .001 | *** |"),
            std::string::npos);
  // lively 1–3: the variances differ (Brown–Forsythe p < .05), so Welch's with fractional df.
  EXPECT_NE(md.find("| lively | 1–3 | Welch | t(34.41) = -2.44 | .020 | * |"), std::string::npos);
  EXPECT_EQ(md.find("| gesture_speed | 1–2"), std::string::npos);  // not asked in condition 1
  const std::string text = formatText(an);
  EXPECT_NE(text.find("t(38) = -4.50, p < .001 ***"), std::string::npos);
}

TEST(StudyReport, SummaryDataShowsBothTests) {
  const auto s = readSummaries(parseCsv(descriptivesCsv(fixtureAnalysis()), "d.csv"));
  const Analysis an = analyze(s);
  const std::string md = formatMarkdown(an);
  EXPECT_NE(md.find("| lively | 1–3 | Student | t(38) = -2.44 |"), std::string::npos) << md;
  EXPECT_NE(md.find("| lively | 1–3 | Welch | t(34.41) = -2.44 |"), std::string::npos);
  EXPECT_EQ(md.find("Brown–Forsythe |"), std::string::npos);
}

TEST(StudyReport, CsvOutputsReReadAndAgreeWithRawAnalysis) {
  const Analysis raw = fixtureAnalysis();
  // Descriptives written with 10 significant digits give back the same tests.
  const Analysis from_summary = analyze(readSummaries(parseCsv(descriptivesCsv(raw), "d.csv")));
  ASSERT_EQ(from_summary.items.size(), raw.items.size());
  for (std::size_t i = 0; i < raw.items.size(); ++i)
    for (std::size_t k = 0; k < raw.items[i].pairs.size(); ++k) {
      EXPECT_NEAR(from_summary.items[i].pairs[k].student.t, raw.items[i].pairs[k].student.t, 1e-8);
      EXPECT_NEAR(from_summary.items[i].pairs[k].welch.df, raw.items[i].pairs[k].welch.df, 1e-6);
    }
  const auto tests = parseCsv(testsCsv(raw), "t.csv");
  ASSERT_GT(tests.records.size(), 1u);
  for (const auto& r : tests.records) EXPECT_EQ(r.fields.size(), tests.records[0].fields.size());
  // header + 2 tests × (8 perception items × 3 pairs + quantity × 3 + 5 gesture items × 1)
  EXPECT_EQ(tests.records.size(), 1u + 2u * (24u + 3u + 5u));
}

TEST(StudyReport, PFormatting) {
  EXPECT_EQ(formatP(0.0004), "p < .001");
  EXPECT_EQ(formatP(0.02613), "p = .026");
  EXPECT_EQ(formatP(1.0), "p = 1.000");
  TTestResult r;
  r.valid = true;
  r.t = -2.3149;
  r.df = 38;
  EXPECT_EQ(formatT(r), "t(38) = -2.31");
  r.df = 33.714;
  EXPECT_EQ(formatT(r), "t(33.71) = -2.31");
}

// Effect sizes and Holm's correction (issue 25 item 3), against a hand computation from the
// fixture's sympathetic item: M (SD) 3.65 (0.67), 3.85 (0.81), 4.50 (0.51), n = 20 each.
TEST(Analysis, CohensDWithItsIntervalAndHolmCorrectedP) {
  const Analysis an = fixtureAnalysis();
  const ItemAnalysis* it = nullptr;
  for (const auto& x : an.items)
    if (x.item == "sympathetic") it = &x;
  ASSERT_NE(it, nullptr);
  ASSERT_EQ(it->pairs.size(), 3u);
  const PairComparison& p13 = it->pairs[1];
  ASSERT_EQ(p13.a, 0);
  ASSERT_EQ(p13.b, 2);
  const auto& g1 = *it->groups[0];
  const auto& g3 = *it->groups[2];
  const double pooled = std::sqrt((19.0 * g1.sd * g1.sd + 19.0 * g3.sd * g3.sd) / 38.0);
  const double d = (g1.mean - g3.mean) / pooled;
  EXPECT_TRUE(p13.d_valid);
  EXPECT_NEAR(p13.d, d, 1e-12);
  EXPECT_NEAR(d, -1.43, 0.01);
  const double se = std::sqrt(40.0 / 400.0 + d * d / 80.0);
  EXPECT_NEAR(p13.d_ci_low, d - 1.959963984540054 * se, 1e-9);
  EXPECT_NEAR(p13.d_ci_high, d + 1.959963984540054 * se, 1e-9);
  // Holm over the three pairs: smallest p × 3, next × 2, largest × 1, kept monotone.
  std::array<double, 3> p{};
  for (int k = 0; k < 3; ++k) p[static_cast<std::size_t>(k)] = it->pairs[k].reported().p;
  EXPECT_NEAR(it->pairs[1].p_holm, std::min(1.0, 3.0 * p[1]), 1e-12);  // 1–3 smallest
  EXPECT_NEAR(it->pairs[2].p_holm, std::max(it->pairs[1].p_holm, std::min(1.0, 2.0 * p[2])), 1e-12);
  EXPECT_NEAR(it->pairs[0].p_holm, std::max(it->pairs[2].p_holm, p[0]), 1e-12);
  const std::string csv = testsCsv(an);
  EXPECT_NE(csv.find(",cohens_d,d_ci_low,d_ci_high,p_holm\n"), std::string::npos);
  EXPECT_NE(formatText(an).find("d = -1.42 [-2.12, -0.73], Holm p < .001"), std::string::npos);
}

}  // namespace
}  // namespace coverbal::study
