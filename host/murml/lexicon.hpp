// Gesture lexicons: Max's own format (root <gestures>, each <gesture id scope> with its
// <function name="…"/>s and <constraints>), so an utterance names a gesture instead of pasting
// its form: ACE <gesture id="g1" lexeme="ENTRY-ID"> or <gesture id="g1" function="NAME"> with an
// <affiliate>, BML <gesture lexeme="…">. Files in ISO-8859-1 or UTF-8 (their XML declaration
// says which; libxml2 reads both).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "host/murml/document.hpp"

namespace coverbal::murml {

struct Lexicon {
  std::string file;
  std::vector<Gesture> entries;  // in file order
};

struct LexiconResult {
  std::optional<Lexicon> lexicon;  // set only when there is no error
  std::vector<Diagnostic> diagnostics;
};

// Reads a lexicon file; a file of another kind (an utterance, BML) is an error saying so.
LexiconResult loadLexicon(const std::string& path);

// Every file of `paths` (duplicates read once), their diagnostics appended to `diagnostics`;
// the ones that loaded without error.
std::vector<Lexicon> loadLexicons(const std::vector<std::string>& paths,
                                  std::vector<Diagnostic>& diagnostics);

// The lexicons found beside an utterance by convention: lexicon.xml and *.lexicon.xml in its
// folder, in name order.
std::vector<std::string> lexiconsBeside(const std::string& utterance_path);

// Fills each referring gesture's constraints (and its scope where it gives none) from the first
// entry, over the lexicons in order, whose id is its lexeme, else whose function name is.
// Errors at the reference: no lexicon loaded, no such entry (naming what is there). An entry
// of a scope the robot lacks (face, legs) is a warning at the reference and the gesture is
// dropped (not performed by the arms instead); only entries used are judged.
std::vector<Diagnostic> resolveLexicon(Document& doc, const std::vector<Lexicon>& lexicons);

// What every command does with an utterance file's references: where a gesture of `doc` refers
// to a lexicon, loads `lexicon_files` and those beside `utterance_path` and resolves them
// (loading diagnostics first). Nothing is read where no gesture refers to a lexicon.
std::vector<Diagnostic> resolveLexiconFor(Document& doc, const std::string& utterance_path,
                                          const std::vector<std::string>& lexicon_files);

// Scopes (MURML gesture or BML behaviour) no robot of this design has: a face, legs.
bool scopeTheRobotLacks(const std::string& scope);

}  // namespace coverbal::murml
