// `coverbal check FILE…`: reads MURML files (utterances, BML, gesture lexicons) and reports
// errors and warnings the way compilers do; `--dump FILE` prints the parsed tree as JSON. An
// utterance's lexicon references are resolved (its lexicons: --lexicon, and those beside it),
// so what plan would reject for the file's sake, check rejects at the same position.
#include <cstdio>
#include <string>
#include <vector>

#include "host/cli/commands.hpp"
#include "host/murml/json_dump.hpp"
#include "host/murml/lexicon.hpp"
#include "host/murml/parser.hpp"

namespace coverbal::cli {

int runCheck(const std::vector<std::string>& args) {
  bool dump = false;
  std::vector<std::string> files, lexicons;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--help" || a == "-h") {
      std::printf(
          "usage: coverbal check [--dump] [--lexicon FILE]... FILE...\n"
          "Reads MURML files (ACE <definition><utterance>, <murml-description>, BML with\n"
          "<murmlgesture>, gesture lexicons <gestures>) and prints errors and warnings as\n"
          "file:line:col: error: ...\n"
          "Exit status 0 when every file parses without error, 1 otherwise.\n"
          "  --lexicon FILE  a gesture lexicon the utterances refer to (repeatable; lexicon.xml\n"
          "                  and *.lexicon.xml beside an utterance are read as well)\n"
          "  --dump   print the parsed tree of the (single) FILE as JSON on stdout\n");
      return 0;
    }
    if (a == "--dump") {
      dump = true;
    } else if (a == "--lexicon") {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "coverbal check: --lexicon needs a FILE\n");
        return 2;
      }
      lexicons.push_back(args[++i]);
    } else if (!a.empty() && a[0] == '-') {
      std::fprintf(stderr, "coverbal check: unknown option '%s'\n", a.c_str());
      return 2;
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::fprintf(stderr,
                 "coverbal check: no input files (usage: coverbal check [--dump] FILE...)\n");
    return 2;
  }
  if (dump && files.size() != 1) {
    std::fprintf(stderr, "coverbal check: --dump takes exactly one FILE\n");
    return 2;
  }
  bool failed = false;
  auto print = [&](const std::vector<murml::Diagnostic>& diags) {
    for (const auto& d : diags) {
      std::fprintf(stderr, "%s\n", d.str().c_str());
      failed |= d.severity == murml::Severity::kError;
    }
  };
  for (const auto& f : files) {
    murml::ParseResult r = murml::parseFile(f);
    print(r.diagnostics);
    if (!r.ok()) failed = true;
    if (r.document) print(murml::resolveLexiconFor(*r.document, f, lexicons));
    if (dump && r.document) std::fputs(murml::toJson(*r.document, r.diagnostics).c_str(), stdout);
  }
  return failed ? 1 : 0;
}

}  // namespace coverbal::cli
