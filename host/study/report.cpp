#include "host/study/report.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace coverbal::study {

namespace {

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Pads to `width` display columns, counting UTF-8 code points ("—", "–" are one column).
std::string padRight(const std::string& s, std::size_t width) {
  std::size_t cols = 0;
  for (unsigned char c : s)
    if ((c & 0xC0) != 0x80) ++cols;
  return cols >= width ? s : s + std::string(width - cols, ' ');
}

std::string num(double v) {
  return fmt("%.10g", v);
}  // CSV: enough digits to recompute

std::string conditionLabel(int c) {
  return std::to_string(c + 1) + " " + kConditionNames[static_cast<std::size_t>(c)];
}

std::string pairLabel(const PairComparison& pc) {
  return std::to_string(pc.a + 1) + "–" + std::to_string(pc.b + 1);
}

std::string testName(bool welch) {
  return welch ? "Welch" : "Student";
}

// The n every group of condition c has, or -1 when they differ (then cells show n).
int uniformN(const Analysis& an, int c) {
  int n = -1;
  for (const auto& it : an.items) {
    const auto& g = it.groups[static_cast<std::size_t>(c)];
    if (!g) continue;
    if (n == -1)
      n = g->n;
    else if (n != g->n)
      return -1;
  }
  return n;
}

std::string cell(const std::optional<GroupSummary>& g, bool show_n) {
  if (!g) return "—";
  std::string s = fmt("%.2f", g->mean) + " (" + fmt("%.2f", g->sd) + ")";
  if (show_n) s += ", n = " + std::to_string(g->n);
  return s;
}

std::string ciText(const TTestResult& r) {
  return "[" + fmt("%.2f", r.ci_low) + ", " + fmt("%.2f", r.ci_high) + "]";
}

std::string varianceText(const std::optional<VarianceTestResult>& v) {
  if (!v || !v->valid) return "—";
  const std::string F = std::isinf(v->F) ? std::string("∞") : fmt("%.2f", v->F);
  return "F(" + fmt("%.0f", v->df1) + ", " + fmt("%.0f", v->df2) + ") = " + F + ", " +
         formatP(v->p);
}

// "  d = -1.42 [-2.11, -0.73], Holm p = .003": the effect size and the corrected p.
std::string dText(const PairComparison& pc) {
  if (!pc.d_valid) return "n/a";
  std::string s = fmt("%.2f", pc.d);  // appended piecewise (GCC 12's -Wrestrict misfires)
  s.append(" [").append(fmt("%.2f", pc.d_ci_low)).append(", ");
  s.append(fmt("%.2f", pc.d_ci_high)).append("]");
  return s;
}

std::string effectText(const PairComparison& pc) {
  std::string s = "  d = ";
  s.append(dText(pc)).append(", Holm ").append(formatP(pc.p_holm));
  return s;
}

// Rows to print for a pair: the chosen test, or both for summary data.
std::vector<std::pair<bool, const TTestResult*>> shownTests(const PairComparison& pc) {
  if (pc.chosen == ChosenTest::kStudent) return {{false, &pc.student}};
  if (pc.chosen == ChosenTest::kWelch) return {{true, &pc.welch}};
  return {{false, &pc.student}, {true, &pc.welch}};
}

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

std::string xmlEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string normalized(const std::string& s) {
  std::string out;
  for (char c : s)
    if (std::isalnum(static_cast<unsigned char>(c)))
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string header(const Analysis& an) {
  std::string s = an.from_raw ? "Raw answers" : "Per-condition summaries";
  if (an.from_raw) {
    s += " (participants:";
    for (int c = 0; c < kNumConditions; ++c)
      s += " " + std::string(kConditionNames[static_cast<std::size_t>(c)]) + " " +
           std::to_string(an.participants[static_cast<std::size_t>(c)]);
    s += ")";
  }
  s += ". Differences are first minus second condition; CI " +
       fmt("%.0f", an.options.confidence * 100) + " %. ";
  s += an.from_raw ? "Test per pair: Welch's where the Brown–Forsythe test gives p < " +
                         fmt("%.2f", an.options.variance_alpha) + ", Student's otherwise."
                   : "No raw data, so no variance test: Student's and Welch's both shown.";
  s += " Marks: + p ≤ .10, * p ≤ .05, ** p ≤ .01, *** p ≤ .001.";
  return s;
}

}  // namespace

std::string pValue(double p) {
  if (p < 0.001) return "< .001";
  std::string s = fmt("%.3f", p);
  if (s[0] == '0') s.erase(0, 1);
  return s;
}

std::string formatP(double p) {
  const std::string v = pValue(p);
  return v[0] == '<' ? "p " + v : "p = " + v;
}

std::string formatT(const TTestResult& r) {
  if (!r.valid) return "n/a";
  const bool integral = std::fabs(r.df - std::round(r.df)) < 1e-9;
  return "t(" + (integral ? fmt("%.0f", r.df) : fmt("%.2f", r.df)) + ") = " + fmt("%.2f", r.t);
}

std::string formatText(const Analysis& an) {
  std::string s = header(an) + "\n\n";
  std::size_t w = 4;
  for (const auto& it : an.items) w = std::max(w, it.item.size());
  s += padRight("item", w);
  std::array<int, kNumConditions> n{};
  for (int c = 0; c < kNumConditions; ++c) {
    n[static_cast<std::size_t>(c)] = uniformN(an, c);
    std::string h = conditionLabel(c);
    if (n[static_cast<std::size_t>(c)] > 0)
      h += " (n=" + std::to_string(n[static_cast<std::size_t>(c)]) + ")";
    s += "  " + padRight(h, 22);
  }
  s += "\n";
  for (const auto& it : an.items) {
    s += padRight(it.item, w);
    for (int c = 0; c < kNumConditions; ++c)
      s += "  " + padRight(cell(it.groups[static_cast<std::size_t>(c)],
                                n[static_cast<std::size_t>(c)] < 0),
                           22);
    s += "\n";
  }
  s += "\n";
  for (const auto& it : an.items) {
    for (const auto& pc : it.pairs) {
      for (const auto& [welch, r] : shownTests(pc)) {
        s += padRight(it.item, w) + "  " + pairLabel(pc) + "  " + padRight(testName(welch), 7) +
             "  ";
        if (!r->valid) {
          s += "not computable (a group has n < 2 or no variance)\n";
          continue;
        }
        s += formatT(*r) + ", " + formatP(r->p) + " " + significanceMark(r->p) + "  diff " +
             fmt("%.2f", r->diff) + ", CI " + ciText(*r);
        if (pc.variance) s += "  (Brown–Forsythe " + varianceText(pc.variance) + ")";
        s += effectText(pc);
        s += "\n";
      }
    }
  }
  return s;
}

std::string formatMarkdown(const Analysis& an) {
  std::string s =
      "# Questionnaire analysis\n\n" + header(an) + "\n\n## Descriptives: M (SD)\n\n| Item |";
  std::array<int, kNumConditions> n{};
  for (int c = 0; c < kNumConditions; ++c) {
    n[static_cast<std::size_t>(c)] = uniformN(an, c);
    s += " " + conditionLabel(c);
    if (n[static_cast<std::size_t>(c)] > 0)
      s += " (n = " + std::to_string(n[static_cast<std::size_t>(c)]) + ")";
    s += " |";
  }
  s += "\n|---|---|---|---|\n";
  for (const auto& it : an.items) {
    s += "| " + it.item + " |";
    for (int c = 0; c < kNumConditions; ++c)
      s += " " + cell(it.groups[static_cast<std::size_t>(c)], n[static_cast<std::size_t>(c)] < 0) +
           " |";
    s += "\n";
  }
  s += "\n## Independent-samples t-tests\n\n| Item | Pair | Test | t(df) | p | Sig. | M diff | " +
       fmt("%.0f", an.options.confidence * 100) + " % CI |" +
       (an.from_raw ? " Brown–Forsythe |" : "") + " Cohen's d [CI] | p (Holm) |" +
       "\n|---|---|---|---|---|---|---|---|" + (an.from_raw ? "---|" : "") + "---|---|\n";
  for (const auto& it : an.items) {
    for (const auto& pc : it.pairs) {
      for (const auto& [welch, r] : shownTests(pc)) {
        s += "| " + it.item + " | " + pairLabel(pc) + " | " + testName(welch) + " | ";
        if (r->valid)
          s += formatT(*r) + " | " + pValue(r->p) + " | " + significanceMark(r->p) + " | " +
               fmt("%.2f", r->diff) + " | " + ciText(*r) + " |";
        else
          s += "n/a | | | | |";
        if (an.from_raw) {  // appended piecewise: GCC 12's -Wrestrict misfires on "lit" + temporary
          s += ' ';
          s += varianceText(pc.variance);
          s += " |";
        }
        s += ' ';
        s += dText(pc);
        s += " | ";
        s += pValue(pc.p_holm);
        s += " |\n";
      }
    }
  }
  return s;
}

std::string descriptivesCsv(const Analysis& an) {
  std::string s = "item,condition,condition_name,n,mean,sd\n";
  for (const auto& it : an.items)
    for (int c = 0; c < kNumConditions; ++c) {
      const auto& g = it.groups[static_cast<std::size_t>(c)];
      if (!g) continue;
      s += csvField(it.item) + "," + std::to_string(c + 1) + "," +
           kConditionNames[static_cast<std::size_t>(c)] + "," + std::to_string(g->n) + "," +
           num(g->mean) + "," + num(g->sd) + "\n";
    }
  return s;
}

std::string testsCsv(const Analysis& an) {
  std::string s =
      "item,condition_a,condition_b,test,reported,diff,se,t,df,p,ci_low,ci_high,confidence,mark,"
      "bf_F,bf_df1,bf_df2,bf_p,cohens_d,d_ci_low,d_ci_high,p_holm\n";
  for (const auto& it : an.items)
    for (const auto& pc : it.pairs)
      for (bool welch : {false, true}) {
        const TTestResult& r = welch ? pc.welch : pc.student;
        const bool reported =
            pc.chosen == ChosenTest::kBoth || (pc.chosen == ChosenTest::kWelch) == welch;
        s += csvField(it.item) + "," + std::to_string(pc.a + 1) + "," + std::to_string(pc.b + 1) +
             "," + (welch ? "welch" : "student") + "," + (reported ? "yes" : "no") + ",";
        if (r.valid)
          s += num(r.diff) + "," + num(r.se) + "," + num(r.t) + "," + num(r.df) + "," + num(r.p) +
               "," + num(r.ci_low) + "," + num(r.ci_high) + "," + num(an.options.confidence) + "," +
               significanceMark(r.p) + ",";
        else
          s += num(r.diff) + ",,,,,,,,";
        if (pc.variance && pc.variance->valid)
          s += (std::isinf(pc.variance->F) ? std::string("inf") : num(pc.variance->F)) + "," +
               num(pc.variance->df1) + "," + num(pc.variance->df2) + "," + num(pc.variance->p);
        else
          s += ",,,";
        s += ",";
        if (pc.d_valid)
          s += num(pc.d) + "," + num(pc.d_ci_low) + "," + num(pc.d_ci_high);
        else
          s += ",,";
        s += ',';
        s += num(pc.p_holm);
        s += '\n';
      }
  return s;
}

std::vector<std::string> defaultChartItems(const Analysis& an) {
  static const char* kPerception[] = {"sympathetic", "competent", "lively",        "active",
                                      "engaged",     "friendly",  "communicative", "funloving"};
  std::vector<std::string> out;
  for (const char* p : kPerception)
    for (const auto& it : an.items)
      if (normalized(it.item) == p) {
        out.push_back(it.item);
        break;
      }
  if (out.empty())
    for (const auto& it : an.items) out.push_back(it.item);
  return out;
}

std::string barChartSvg(const Analysis& an, const std::vector<std::string>& items) {
  std::vector<const ItemAnalysis*> chosen;
  for (const auto& name : items) {
    const auto it = std::find_if(an.items.begin(), an.items.end(),
                                 [&](const ItemAnalysis& a) { return a.item == name; });
    if (it == an.items.end()) throw std::invalid_argument("no item '" + name + "' to chart");
    chosen.push_back(&*it);
  }
  // Layout in px: a plot area of one 96-px group per item, three 24-px bars per group.
  const double left = 70, right = 170, top = 50, bottom = 80;
  const double group_w = 96, bar_w = 24, plot_h = 300;
  const double plot_w = group_w * static_cast<double>(std::max<std::size_t>(chosen.size(), 1));
  const double width = left + plot_w + right, height = top + plot_h + bottom;
  auto y = [&](double v) {  // scale value (1–5) → px, clipped to the plot area
    v = std::clamp(v, static_cast<double>(kScaleMin), static_cast<double>(kScaleMax));
    return top + plot_h * (kScaleMax - v) / (kScaleMax - kScaleMin);
  };
  static const char* kColours[kNumConditions] = {"#9e9e9e", "#1f77b4", "#ff7f0e"};

  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + fmt("%.0f", width) + "\" height=\"" +
       fmt("%.0f", height) + "\" viewBox=\"0 0 " + fmt("%.0f", width) + " " + fmt("%.0f", height) +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s += "<title>Perception of the robot: mean rating per condition</title>\n";
  s += "<rect x=\"0\" y=\"0\" width=\"" + fmt("%.0f", width) + "\" height=\"" +
       fmt("%.0f", height) + "\" fill=\"white\"/>\n";
  s += "<text x=\"" + fmt("%.1f", left + plot_w / 2) +
       "\" y=\"24\" text-anchor=\"middle\" font-size=\"15\">" +
       "Perception of the robot (mean, error bars ±1 SD)</text>\n";
  // Grid and y ticks.
  s += "<g id=\"y-axis\" stroke=\"#cccccc\">\n";
  for (int v = kScaleMin; v <= kScaleMax; ++v)
    s += "<line x1=\"" + fmt("%.1f", left) + "\" y1=\"" + fmt("%.1f", y(v)) + "\" x2=\"" +
         fmt("%.1f", left + plot_w) + "\" y2=\"" + fmt("%.1f", y(v)) + "\"/>\n";
  s += "</g>\n<g id=\"y-ticks\" text-anchor=\"end\">\n";
  for (int v = kScaleMin; v <= kScaleMax; ++v)
    s += "<text x=\"" + fmt("%.1f", left - 8) + "\" y=\"" + fmt("%.1f", y(v) + 4) + "\">" +
         std::to_string(v) + "</text>\n";
  s += "</g>\n";
  s += "<text id=\"y-label\" transform=\"translate(" + fmt("%.1f", left - 40) + "," +
       fmt("%.1f", top + plot_h / 2) +
       ") rotate(-90)\" text-anchor=\"middle\">Mean rating (1 = not appropriate … 5 = very "
       "appropriate)</text>\n";
  s += "<text id=\"x-label\" x=\"" + fmt("%.1f", left + plot_w / 2) + "\" y=\"" +
       fmt("%.1f", height - 20) + "\" text-anchor=\"middle\">Perception item</text>\n";
  // Bars.
  s += "<g id=\"bars\">\n";
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const double gx =
        left + group_w * static_cast<double>(i) + (group_w - kNumConditions * bar_w) / 2;
    for (int c = 0; c < kNumConditions; ++c) {
      const auto& g = chosen[i]->groups[static_cast<std::size_t>(c)];
      if (!g) continue;
      const double x = gx + bar_w * c;
      const double yt = y(g->mean), yb = y(kScaleMin);
      s += "<rect class=\"bar\" x=\"" + fmt("%.1f", x) + "\" y=\"" + fmt("%.1f", yt) +
           "\" width=\"" + fmt("%.1f", bar_w - 2) + "\" height=\"" + fmt("%.1f", yb - yt) +
           "\" fill=\"" + kColours[c] + "\"><title>" + xmlEscape(chosen[i]->item) + ", " +
           kConditionNames[static_cast<std::size_t>(c)] + ": M = " + fmt("%.2f", g->mean) +
           ", SD = " + fmt("%.2f", g->sd) + ", n = " + std::to_string(g->n) + "</title></rect>\n";
      const double cx = x + (bar_w - 2) / 2;
      const double e_hi = y(g->mean + g->sd), e_lo = y(g->mean - g->sd);
      s += "<path class=\"error-bar\" stroke=\"black\" fill=\"none\" d=\"M" + fmt("%.1f", cx) +
           " " + fmt("%.1f", e_lo) + " V" + fmt("%.1f", e_hi) + " M" + fmt("%.1f", cx - 4) + " " +
           fmt("%.1f", e_hi) + " H" + fmt("%.1f", cx + 4) + " M" + fmt("%.1f", cx - 4) + " " +
           fmt("%.1f", e_lo) + " H" + fmt("%.1f", cx + 4) + "\"/>\n";
    }
    s += "<text class=\"x-tick\" x=\"" +
         fmt("%.1f", left + group_w * (static_cast<double>(i) + 0.5)) + "\" y=\"" +
         fmt("%.1f", top + plot_h + 18) + "\" text-anchor=\"middle\">" +
         xmlEscape(chosen[i]->item) + "</text>\n";
  }
  s += "</g>\n";
  // Axes.
  s += "<path stroke=\"black\" fill=\"none\" d=\"M" + fmt("%.1f", left) + " " + fmt("%.1f", top) +
       " V" + fmt("%.1f", top + plot_h) + " H" + fmt("%.1f", left + plot_w) + "\"/>\n";
  // Legend.
  s += "<g id=\"legend\">\n";
  for (int c = 0; c < kNumConditions; ++c) {
    const double ly = top + 10 + 22 * c;
    s += "<rect x=\"" + fmt("%.1f", left + plot_w + 20) + "\" y=\"" + fmt("%.1f", ly) +
         "\" width=\"14\" height=\"14\" fill=\"" + kColours[c] + "\"/>\n";
    s += "<text x=\"" + fmt("%.1f", left + plot_w + 40) + "\" y=\"" + fmt("%.1f", ly + 11) + "\">" +
         conditionLabel(c) + "</text>\n";
  }
  s += "</g>\n</svg>\n";
  return s;
}

}  // namespace coverbal::study
