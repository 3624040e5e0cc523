// Internal to the pose-file parsers (core/import_poses*.cc), not public API: the pose-format
// registry (PoseFormat, PoseFormats) and what several parsers share.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/import.h"
#include "core/import_text.h"
#include "core/session_io.h"

namespace spherecal::pose_import {
using import_text::Excerpt;
using import_text::LexRules;
using import_text::Lower;
using import_text::SourceText;
using import_text::Token;
using import_text::TokenCursor;
using import_text::TokenKind;
using import_text::Trim;

// A token range [begin, end) of a statement or an argument.
struct Range {
  size_t begin = 0;
  size_t end = 0;
  bool empty() const { return begin >= end; }
};

// A motion instruction's reference to a pose, resolved once every declaration is known.
struct Visit {
  std::string name;         // Declared name; empty for an inline pose.
  size_t inline_index = 0;  // Index into declared for an inline pose.
  int line = 0;
  std::string frame;                   // The frames the instruction names, if any.
  const SourceText* source = nullptr;  // The file of `line` (AddVisit: the current one).
};

// "a, b, c" of at most `cap` names, then " and K more".
std::string NameList(const std::vector<std::string>& names, size_t cap = 10);

// Collects the poses of one file: checks names, converts values, keeps the motion order.
class PoseCollector {
 public:
  PoseCollector(const SourceText& source, PoseFile* file, bool case_sensitive)
      : main_(&source), source_(&source), file_(file), case_sensitive_(case_sensitive) {}

  // The file whose lines declarations, visits and warnings refer to from now on (the .dat of a
  // KUKA program while it is read); the pose file itself by default.
  void SetSource(const SourceText& source) { source_ = &source; }
  // Where Finish says an undeclared name was looked for ("this file" by default).
  void SetDeclarationsPlace(std::string place) { declarations_place_ = std::move(place); }

  // Adds a declared pose (values in file->convention and file->units); returns its index.
  size_t Add(ImportedPose pose) {
    const std::string key = Key(pose.name);
    if (auto it = index_.find(key); it != index_.end()) {
      source_->Fail(pose.line, pose.name + " is declared twice (first at line " +
                                   std::to_string(file_->declared[it->second].line) + ")");
    }
    pose.convention = file_->convention;
    pose.units = file_->units;
    if (!pose.number) pose.number = LastNumber(pose.name);
    if (source_ != main_) pose.file = source_->name();
    std::string error;
    const double length_to_mm = file_->units == "m" ? 1000.0 : 1.0;
    if (!CheckPoseRange(pose.convention, pose.values, length_to_mm, &error) ||
        !PoseFromValues(pose.convention, pose.values, length_to_mm, &pose.transform, &error)) {
      source_->Fail(pose.line, pose.name + ": " + error);
    }
    index_[key] = file_->declared.size();
    file_->declared.push_back(std::move(pose));
    return file_->declared.size() - 1;
  }

  bool Has(const std::string& name) const { return index_.count(Key(name)) > 0; }

  // A declaration that is read but not listed (joint angles, a placeholder, no value): a motion
  // to it is warned as `reason` ("an all-zero placeholder") rather than as undeclared.
  void Skip(const std::string& name, int line, const std::string& reason) {
    skipped_.emplace(Key(name), Skipped{line, reason, source_});
  }
  bool IsSkipped(const std::string& name) const { return skipped_.count(Key(name)) > 0; }

  // The name of an inline pose at `line`: "*line26", then "*line26b", "*line26c", ... when the
  // line holds several (a MoveC's circle point and end point).
  std::string InlineName(int line) const {
    const std::string base = "*line" + std::to_string(line);
    std::string name = base;
    for (size_t k = 1; Has(name); ++k) {
      name = base + std::string((k - 1) / 25, 'z') + static_cast<char>('b' + (k - 1) % 25);
    }
    return name;
  }

  std::vector<ImportedPose>& declared() { return file_->declared; }
  const PoseFile& file() const { return *file_; }

  void AddVisit(Visit visit) {
    if (!visit.source) visit.source = source_;
    visits_.push_back(std::move(visit));
  }
  void SawMotion() { saw_motion_ = true; }

  // Resolves the visits into file->motion_order (first visit of each pose). `undeclared_fails`:
  // a visit of an undeclared name is an error (FANUC) rather than a skipped warning. Declared
  // poses that no motion visits are left out with one warning naming them.
  void Finish(bool undeclared_fails) {
    if (!saw_motion_ && visits_.empty()) return;
    std::vector<size_t> order;
    std::map<size_t, int> first_line;
    for (const Visit& v : visits_) {
      const SourceText& where = *v.source;
      size_t index = v.inline_index;
      if (!v.name.empty()) {
        auto it = index_.find(Key(v.name));
        if (it == index_.end()) {
          if (auto s = skipped_.find(Key(v.name)); s != skipped_.end()) {
            Warn(where, v.line,
                 v.name + " is moved to but is " + s->second.reason + " (" +
                     s->second.source->Where(s->second.line) + "); skipped");
            continue;
          }
          const std::string message =
              v.name + " is moved to but not declared in " + declarations_place_;
          if (undeclared_fails) where.Fail(v.line, message);
          Warn(where, v.line, message + "; skipped");
          continue;
        }
        index = it->second;
      }
      ImportedPose& pose = file_->declared[index];
      if (auto it = first_line.find(index); it != first_line.end()) {
        Warn(where, v.line,
             pose.name + " is moved to again (first at line " + std::to_string(it->second) +
                 "); it is listed once");
        continue;
      }
      first_line[index] = v.line;
      if (pose.frame.empty()) pose.frame = v.frame;
      order.push_back(index);
    }
    std::vector<std::string> unused;
    for (size_t i = 0; i < file_->declared.size(); ++i) {
      if (!first_line.count(i)) unused.push_back(file_->declared[i].name);
    }
    if (!order.empty() && !unused.empty()) {
      file_->warnings.push_back(main_->name() + ": " + std::to_string(unused.size()) + " of " +
                                std::to_string(file_->declared.size()) +
                                " declared positions are not used by any motion and are left "
                                "out: " +
                                NameList(unused));
    }
    file_->motion_order = order;
  }

  void Warn(int line, const std::string& message) { Warn(*source_, line, message); }
  void Warn(const SourceText& source, int line, const std::string& message) {
    file_->warnings.push_back(source.Where(line) + ": " + message);
  }

 private:
  struct Skipped {
    int line;
    std::string reason;
    const SourceText* source;
  };

  std::string Key(const std::string& name) const { return case_sensitive_ ? name : Lower(name); }

  const SourceText* main_;
  const SourceText* source_;
  PoseFile* file_;
  bool case_sensitive_;
  std::string declarations_place_ = "this file";
  std::map<std::string, size_t> index_;
  std::map<std::string, Skipped> skipped_;
  std::vector<Visit> visits_;
  bool saw_motion_ = false;
};

// Splits tokens [range) at top-level commas (depth over (), [] and {}).
std::vector<Range> SplitArguments(const std::vector<Token>& tokens, Range range);

// Index of the bracket closing the one at `open` (any of () [] {}), or `end` if unbalanced.
size_t MatchingClose(const std::vector<Token>& tokens, size_t open, size_t end);

// A bracketed list of numbers and lists, as in RAPID "[[1,2,3],[1,0,0,0]]" or UR "[.1, .2]".
struct ValueList {
  std::vector<double> numbers;   // When this is a list of numbers.
  std::vector<ValueList> lists;  // When this is a list of lists.
  int line = 0;
};

// Reads the list at the cursor's '[' (lists nested at most 16 deep); errors name `what`.
ValueList ParseValueList(TokenCursor* c, const std::string& what, int depth = 0);

std::string Upper(std::string_view text);

// The text of tokens [r), concatenated without spaces.
std::string TokensText(const std::vector<Token>& tokens, Range r);

// Whether every value is 0 (a placeholder, not taught yet).
bool AllZero(const std::vector<double>& values);

// The values of one extended axis (FANUC E1 of GP1, KUKA E1, ABB eax_a, ...) of the poses:
// (declared index, value).
struct ExtendedAxis {
  std::string unit;  // As written; empty if the file does not say.
  std::vector<std::pair<size_t, double>> values;
};
using ExtendedAxes = std::map<std::string, ExtendedAxis>;

// Warns of extended axes (an integrated rail E1, ...) that vary or are not zero over the listed
// poses: the poses are of the arm on its carriage.
void WarnExtendedAxes(const SourceText& src, const ExtendedAxes& extended, PoseCollector* out);

// ----------------------------------------------------------------------------------- registry

// What a format's parser reads and writes.
struct ParseContext {
  const SourceText& src;
  // The file read with src (a KUKA program's .dat, see PoseFormat::companion_extension), or
  // nullptr.
  const SourceText* companion;
  const PoseImportOptions& options;
  PoseFile* file;      // format, convention and units are set before parse, when fixed.
  PoseCollector* out;  // Collects file's poses.
};

// One pose-file format: how it is recognised, what it holds, and its parser.
struct PoseFormat {
  const char* name = "";  // PoseFile::format: "FANUC TP listing".
  // Lower case, with the dot ({".ls"}): a file with one of these is of this format (unless a
  // format claiming the extension recognises it, see claimed_extensions). Unique over formats.
  std::vector<std::string> extensions;
  // Other formats' extensions of which a file is of this format when `sniff` recognises it
  // (Universal Robots: a .txt or .csv with p[...] literals).
  std::vector<std::string> claimed_extensions;
  // Recognises the format from the content when no extension decides (tried in registry order):
  // `upper_prefix` is the text's first MiB in upper case. nullptr: never.
  bool (*sniff)(const std::string& upper_prefix, const std::string& text) = nullptr;
  std::optional<PoseConvention> convention;  // Fixed by the format; nullopt: the parser sets it.
  const char* units = nullptr;               // Fixed ("mm", "m"); nullptr: the parser sets them.
  bool case_sensitive_names = false;         // Pose names ("p1" and "P1" differ).
  // The extension of the file read with a program (a KUKA .src's .dat): same stem, beside it.
  const char* companion_extension = nullptr;
  // Whether the frame the motions name (ImportedPose::frame) has the flange as its tool; if not
  // the poses are warned to be of that tool. nullptr: the format names no tool.
  bool (*flange_frame)(const std::string& frame) = nullptr;
  // Said (after the file name) when no pose names its frame (a KUKA file without FDAT), or
  // nullptr.
  const char* unnamed_tool = nullptr;
  // A table: translations all below 5 mm are said to look like metres (a program's unit is the
  // controller's, and its small values are placeholders or local frames).
  bool table = false;
  void (*parse)(const ParseContext& context) = nullptr;
};

// The registry, in the order content is recognised (import_poses.cc).
const std::vector<PoseFormat>& PoseFormats();

// The formats, one a file core/import_poses_<name>.cc.
PoseFormat FanucFormat();
PoseFormat KukaDataFormat();
PoseFormat KukaProgramFormat();
PoseFormat RapidFormat();
PoseFormat UrFormat();
PoseFormat CsvFormat();

}  // namespace spherecal::pose_import
