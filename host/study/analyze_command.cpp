// `coverbal analyze`: the questionnaire analysis of the kitchen study.
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "host/cli/commands.hpp"
#include "host/study/analysis.hpp"
#include "host/study/csv.hpp"
#include "host/study/questionnaire.hpp"
#include "host/study/report.hpp"
#include "host/study/study_dir.hpp"

namespace coverbal::cli {

namespace {

void writeFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": error: cannot write the file");
}

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::size_t b = 0;
  while (b <= s.size()) {
    const std::size_t e = std::min(s.find(',', b), s.size());
    if (e > b) out.push_back(s.substr(b, e - b));
    b = e + 1;
  }
  return out;
}

bool parseLevel(const std::string& s, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size() && out > 0.0 && out < 1.0;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

int runAnalyze(const std::vector<std::string>& args) {
  std::string input, out_dir, form_path = "examples/kitchen/kitchen.study.json";
  bool summary = false;
  std::vector<std::string> chart_items;
  study::AnalysisOptions options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: coverbal analyze RESPONSES.csv [options]\n"
          "       coverbal analyze --summary SUMMARY.csv [options]\n"
          "       coverbal analyze STUDYDIR [--study FILE] [options]\n"
          "Analyses the kitchen study's questionnaire: M (SD) per condition and item, and the\n"
          "independent-samples t-tests 1-2, 1-3, 2-3 (t, df, two-sided p, CI of the difference,\n"
          "marks + p<=.10 * p<=.05 ** p<=.01 *** p<=.001).\n\n"
          "RESPONSES.csv: header id,condition,<item>,...; one row per participant; condition 1-3 "
          "or\n"
          "  unimodal|congruent|incongruent; items integers 1-5, empty where not asked. Per pair,\n"
          "  Welch's test is used where a Brown-Forsythe test finds unequal variances, else "
          "Student's.\n"
          "SUMMARY.csv: header item,condition,mean,sd,n; both tests are shown.\n"
          "STUDYDIR: the study's folder (default study-sessions/): the answers of\n"
          "  `study questionnaire` (P.answers.jsonl, items from --study, default\n"
          "  examples/kitchen/kitchen.study.json), checked against assignment.csv and the\n"
          "  session logs (P.jsonl), whose executed sync errors are shown beside each\n"
          "  participant; mixed or duplicate participants are refused.\n"
          "Every pair also gets Cohen's d with its CI and the Holm-corrected p.\n\n"
          "options:\n"
          "  --out DIR              write analysis.md, descriptives.csv, t_tests.csv, "
          "perception.svg\n"
          "  --chart-items A,B,...  items of the bar chart (default: the perception items "
          "present)\n"
          "  --confidence C         CI level (default 0.95)\n"
          "  --variance-alpha A     Brown-Forsythe level that selects Welch's test (default "
          "0.05)\n");
      return 0;
    } else if (a == "--summary" && has_value) {
      summary = true;
      input = args[++i];
    } else if (a == "--study" && has_value) {
      form_path = args[++i];
    } else if (a == "--out" && has_value) {
      out_dir = args[++i];
    } else if (a == "--chart-items" && has_value) {
      chart_items = splitList(args[++i]);
    } else if (a == "--confidence" && has_value) {
      if (!parseLevel(args[++i], options.confidence)) {
        std::fprintf(stderr,
                     "coverbal analyze: --confidence needs a number in (0, 1), e.g. 0.95\n");
        return 2;
      }
    } else if (a == "--variance-alpha" && has_value) {
      if (!parseLevel(args[++i], options.variance_alpha)) {
        std::fprintf(stderr,
                     "coverbal analyze: --variance-alpha needs a number in (0, 1), e.g. 0.05\n");
        return 2;
      }
    } else if (!a.empty() && a[0] != '-' && input.empty()) {
      input = a;
    } else {
      std::fprintf(stderr, "coverbal analyze: unknown or incomplete option '%s' (see --help)\n",
                   a.c_str());
      return 2;
    }
  }
  if (input.empty()) {
    std::fprintf(stderr, "coverbal analyze: no input file (see --help)\n");
    return 2;
  }
  try {
    std::optional<study::StudyForm> form;
    std::optional<study::StudyData> data;
    study::Analysis an;
    if (!summary && std::filesystem::is_directory(input)) {
      form = study::loadStudyForm(form_path);
      data = study::readStudyDir(input, *form);
      an = study::analyze(data->responses, options);
    } else {
      const study::CsvTable csv = study::parseCsvFile(input);
      an = summary ? study::analyze(study::readSummaries(csv), options)
                   : study::analyze(study::readResponses(csv), options);
    }
    if (chart_items.empty()) chart_items = study::defaultChartItems(an);
    const std::string svg = study::barChartSvg(an, chart_items);  // validates the item names
    std::fputs(study::formatText(an).c_str(), stdout);
    if (data) std::fputs(study::participantsText(*data).c_str(), stdout);
    if (!out_dir.empty()) {
      const std::filesystem::path dir(out_dir);
      std::filesystem::create_directories(dir);
      writeFile(dir / "analysis.md", study::formatMarkdown(an));
      writeFile(dir / "descriptives.csv", study::descriptivesCsv(an));
      writeFile(dir / "t_tests.csv", study::testsCsv(an));
      writeFile(dir / "perception.svg", svg);
      if (data) writeFile(dir / "participants.csv", study::participantsCsv(*data, *form));
      std::printf("\nwrote %s/{analysis.md, descriptives.csv, t_tests.csv, perception.svg}\n",
                  out_dir.c_str());
    }
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
}

}  // namespace coverbal::cli
