// Pose file parsers: FANUC .ls, KUKA .src/.dat, ABB RAPID, Universal Robots script, CSV.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/import.h"
#include "core/import_text.h"
#include "core/session_io.h"

namespace spherecal {
namespace fs = std::filesystem;
using import_text::Excerpt;
using import_text::LexRules;
using import_text::Lower;
using import_text::SourceText;
using import_text::Token;
using import_text::TokenCursor;
using import_text::TokenKind;
using import_text::Trim;

namespace {

enum class Format { kFanuc, kKuka, kKukaProgram, kRapid, kUr, kCsv };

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
std::string NameList(const std::vector<std::string>& names, size_t cap = 10) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < cap; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > cap) s += " and " + std::to_string(names.size() - cap) + " more";
  return s;
}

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
std::vector<Range> SplitArguments(const std::vector<Token>& tokens, Range range) {
  std::vector<Range> args;
  int depth = 0;
  size_t start = range.begin;
  for (size_t i = range.begin; i < range.end; ++i) {
    const Token& t = tokens[i];
    if (t.kind != TokenKind::kPunct) continue;
    if (t.Is("(") || t.Is("[") || t.Is("{")) ++depth;
    if (t.Is(")") || t.Is("]") || t.Is("}")) --depth;
    if (depth == 0 && t.Is(",")) {
      args.push_back({start, i});
      start = i + 1;
    }
  }
  if (start < range.end || !args.empty()) args.push_back({start, range.end});
  return args;
}

// Index of the bracket closing the one at `open` (any of () [] {}), or `end` if unbalanced.
size_t MatchingClose(const std::vector<Token>& tokens, size_t open, size_t end) {
  int depth = 0;
  for (size_t i = open; i < end; ++i) {
    const Token& t = tokens[i];
    if (t.kind != TokenKind::kPunct) continue;
    if (t.Is("(") || t.Is("[") || t.Is("{")) ++depth;
    if ((t.Is(")") || t.Is("]") || t.Is("}")) && --depth == 0) return i;
  }
  return end;
}

// A bracketed list of numbers and lists, as in RAPID "[[1,2,3],[1,0,0,0]]" or UR "[.1, .2]".
struct ValueList {
  std::vector<double> numbers;   // When this is a list of numbers.
  std::vector<ValueList> lists;  // When this is a list of lists.
  int line = 0;
};

ValueList ParseValueList(TokenCursor* c, const std::string& what, int depth = 0) {
  constexpr int kMaxDepth = 16;  // A robtarget array is 3 deep.
  ValueList list;
  list.line = c->Line();
  if (depth >= kMaxDepth) {
    c->Fail(what + ": lists nested deeper than " + std::to_string(kMaxDepth) + " levels");
  }
  c->Expect("[", what);
  if (c->Accept("]")) return list;
  do {
    if (c->Peek().Is("[")) {
      if (!list.numbers.empty()) c->Fail(what + ": a list mixes numbers and lists");
      list.lists.push_back(ParseValueList(c, what, depth + 1));
    } else {
      if (!list.lists.empty()) c->Fail(what + ": a list mixes numbers and lists");
      list.numbers.push_back(c->ExpectNumber(what));
    }
  } while (c->Accept(","));
  c->Expect("]", what);
  return list;
}

std::string JoinNumbers(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + FormatDouble(v[i]);
  return s + "]";
}

std::string Upper(std::string_view text) {
  std::string s(text);
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  return s;
}

std::string TokensText(const std::vector<Token>& tokens, Range r) {
  std::string s;
  for (size_t i = r.begin; i < r.end; ++i) s += tokens[i].text;
  return s;
}

// ------------------------------------------------------------------------------------- FANUC

// FANUC register and position comments, as in P[3:"approach"] or PR[100:2" EDGE SEARCH 1], run
// from the ':' to the closing ']' and may hold any character (quotes too): blanked, keeping the
// length so that offsets and lines stay, before the text is tokenized.
std::string BlankRegisterComments(const std::string& text) {
  std::string out = text;
  auto blank = [](char c) { return c == ' ' || c == '\t'; };
  for (size_t i = 0; i < out.size(); ++i) {
    if (out[i] != '[') continue;
    size_t k = i + 1;
    while (k < out.size() && blank(out[k])) ++k;
    const size_t digits = k;
    while (k < out.size() && std::isdigit(static_cast<unsigned char>(out[k]))) ++k;
    if (k == digits) continue;
    while (k < out.size() && blank(out[k])) ++k;
    if (k >= out.size() || out[k] != ':') continue;
    const size_t close = out.find_first_of("]\n", k);
    if (close == std::string::npos || out[close] != ']') continue;
    std::fill(out.begin() + static_cast<long>(k) + 1, out.begin() + static_cast<long>(close), ' ');
    i = close;
  }
  return out;
}

// The values of one extended axis (FANUC E1 of GP1, KUKA E1, ABB eax_a, ...) of the poses:
// (declared index, value).
struct ExtendedAxis {
  std::string unit;  // As written; empty if the file does not say.
  std::vector<std::pair<size_t, double>> values;
};
using ExtendedAxes = std::map<std::string, ExtendedAxis>;

void ParseFanucPositions(const SourceText& src, size_t begin, size_t end, PoseCollector* out,
                         ExtendedAxes* extended) {
  LexRules rules;
  rules.single_quotes = true;
  const std::vector<Token> tokens = import_text::Tokenize(src, begin, end, rules);
  TokenCursor c(src, tokens);
  while (!c.AtEnd()) {
    const int line = c.Line();
    c.Expect("P", "/POS");
    c.Expect("[", "/POS position");
    const int n = c.ExpectInt("/POS position number");
    const std::string name = "P[" + std::to_string(n) + "]";
    if (c.Accept(":")) {
      while (!c.AtEnd() && !c.Peek().Is("]")) c.Next();  // P[3:"approach"]: a comment.
    }
    c.Expect("]", name);
    c.Expect("{", name);
    std::map<std::string, double> fields;
    std::map<std::string, std::pair<double, std::string>> axes;  // "E1" -> value, unit.
    std::string config, uf, ut;
    bool gp1 = false;
    while (!c.Accept("}")) {
      if (c.AtEnd()) c.Fail(name + ": expected '}' closing the position");
      const std::string group = c.ExpectIdent(name + " group (GP1:)");
      c.Expect(":", name + " " + group);
      const bool keep = Lower(group) == "gp1";
      gp1 = gp1 || keep;
      while (!c.Peek().Is("}") && !c.AtEnd() &&
             !(c.Peek().kind == TokenKind::kIdent && Lower(c.Peek().text).rfind("gp", 0) == 0 &&
               c.Peek(1).Is(":"))) {
        const std::string key = c.ExpectIdent(name + " field");
        const std::string what = name + " " + key;
        if (c.Accept(":")) {
          const std::string value(c.Next().text);
          // KONFIG: a German listing's CONFIG.
          if (keep && (Lower(key) == "config" || Lower(key) == "konfig")) config = value;
          if (keep && Lower(key) == "uf") uf = value;
          if (keep && Lower(key) == "ut") ut = value;
        } else {
          c.Expect("=", what);
          const int value_line = c.Line();
          const double value = c.ExpectNumber(what);
          const std::string unit = c.Peek().kind == TokenKind::kIdent ? c.ExpectIdent(what) : "";
          if (keep) {
            const std::string k = Lower(key);
            const bool numbered = k.size() >= 2 && std::all_of(k.begin() + 1, k.end(), [](char ch) {
                                    return std::isdigit(static_cast<unsigned char>(ch)) != 0;
                                  });
            if (numbered && k[0] == 'j') {
              src.Fail(value_line, name + " is in joint representation (" + key +
                                       "): joint angles need the robot's kinematic model to "
                                       "become a pose; convert the program to Cartesian "
                                       "representation on the controller (POSITION > [REPRE] > "
                                       "Cartesian) and print it again");
            }
            if (numbered && k[0] == 'e') axes[Upper(key)] = {value, unit};
            const bool linear = k == "x" || k == "y" || k == "z";
            const bool angular = k == "w" || k == "p" || k == "r";
            if ((linear && Lower(unit) != "mm") || (angular && Lower(unit) != "deg")) {
              src.Fail(value_line, what + ": expected the unit " + (linear ? "mm" : "deg") +
                                       ", got '" + Excerpt(unit) + "'");
            }
            if ((linear || angular) && !fields.emplace(k, value).second) {
              src.Fail(value_line, what + " is given twice");
            }
          }
        }
        c.Accept(",");
      }
    }
    c.Expect(";", name);
    if (!gp1) src.Fail(line, name + ": no GP1 (robot group) data");
    ImportedPose pose;
    pose.name = name;
    pose.number = n;
    pose.line = line;
    for (const char* k : {"x", "y", "z", "w", "p", "r"}) {
      auto it = fields.find(k);
      if (it == fields.end()) {
        std::string upper = k;
        upper[0] = static_cast<char>(std::toupper(upper[0]));
        src.Fail(line, name + ": missing " + upper + " (expected X, Y, Z mm and W, P, R deg)");
      }
      pose.values.push_back(it->second);
    }
    pose.config = config;
    if (!uf.empty() || !ut.empty()) pose.frame = "UF " + uf + ", UT " + ut;
    const size_t index = out->Add(std::move(pose));
    for (const auto& [axis, value] : axes) {
      ExtendedAxis& e = (*extended)[axis];
      if (e.unit.empty()) e.unit = value.second;
      e.values.emplace_back(index, value.first);
    }
  }
}

// "PR[5]" for the register at tokens[i] == PR (followed by '['), or its text if not a number.
std::string FanucRegister(const std::vector<Token>& tokens, size_t i, size_t end) {
  if (i + 3 < end && tokens[i + 2].kind == TokenKind::kNumber &&
      (tokens[i + 3].Is("]") || tokens[i + 3].Is(":"))) {
    return "PR[" + std::string(tokens[i + 2].text) + "]";
  }
  const size_t close = MatchingClose(tokens, i + 1, end);
  std::string s;
  for (size_t k = i; k < end && k <= close; ++k) s += tokens[k].text;
  return Excerpt(s);
}

void ParseFanucProgram(const SourceText& src, int begin_line, int end_line, PoseCollector* out) {
  // Statements: "  12:L P[3] 100mm/sec FINE ;", continued on lines that start with ':'.
  struct Statement {
    int line;
    size_t begin, end;
  };
  std::vector<Statement> statements;
  for (int line = begin_line; line < end_line; ++line) {
    const std::string_view text = src.Line(line);
    size_t i = 0;
    while (i < text.size() && std::isspace(static_cast<unsigned char>(text[i]))) ++i;
    size_t digits = i;
    while (digits < text.size() && std::isdigit(static_cast<unsigned char>(text[digits]))) {
      ++digits;
    }
    if (digits > i && digits < text.size() && text[digits] == ':') {
      statements.push_back({line, src.LineStart(line) + digits + 1, src.LineEnd(line)});
    } else if (!statements.empty() && !Trim(text).empty()) {
      statements.back().end = src.LineEnd(line);
    }
  }
  LexRules rules;
  rules.single_quotes = true;
  for (const Statement& s : statements) {
    const std::string_view text =
        Trim(std::string_view(src.text()).substr(s.begin, s.end - s.begin));
    if (text.empty() || text[0] == '!' || text.substr(0, 2) == "//") continue;  // Comments.
    if (text.size() < 2 || std::string_view("JLCA").find(text[0]) == std::string_view::npos ||
        !std::isspace(static_cast<unsigned char>(text[1]))) {
      continue;
    }
    out->SawMotion();
    const std::vector<Token> tokens = import_text::Tokenize(src, s.begin, s.end, rules);
    const size_t end = tokens.size() - 1;
    std::string target;  // The first P[n] moved to, for the Skip warning.
    int depth = 0;
    for (size_t i = 0; i < end; ++i) {
      const Token& t = tokens[i];
      if (t.Is("[")) ++depth;
      if (t.Is("]")) --depth;
      // WKZ_Offset: a German listing's Tool_Offset.
      if (t.Is("offset") || t.Is("tool_offset") || t.Is("wkz_offset") || t.Is("voffset")) {
        out->Warn(s.line, "this motion has an offset (" + std::string(t.text) +
                              "): the robot was not at the recorded position");
      }
      // A target: the first token after the motion type, or after ':' (C's end point).
      const bool target_place = i == 1 || (depth == 0 && i > 1 && tokens[i - 1].Is(":"));
      if (target_place && t.kind == TokenKind::kIdent && t.text == "PR" && tokens[i + 1].Is("[")) {
        out->Warn(s.line, "a move to the position register " + FanucRegister(tokens, i, end) +
                              ", which is set at run time, not in this listing; skipped");
        continue;
      }
      if (t.Is("skip") && tokens[i + 1].Is(",")) {
        std::string stored;
        for (size_t k = i + 2; k + 5 < end; ++k) {
          if (tokens[k].kind == TokenKind::kIdent && tokens[k].text == "PR" &&
              tokens[k + 1].Is("[")) {
            const size_t close = MatchingClose(tokens, k + 1, end);
            if (close + 2 < end && tokens[close + 1].Is("=") &&
                (tokens[close + 2].Is("lpos") || tokens[close + 2].Is("jpos"))) {
              stored = " (recorded in " + FanucRegister(tokens, k, end) + ")";
            }
          }
        }
        out->Warn(s.line, "a Skip (search) move: the robot stops where the skip condition is met" +
                              stored + ", not necessarily at " +
                              (target.empty() ? std::string("its target") : target) +
                              (target.empty() ? "" : ", which is listed"));
        continue;
      }
      if (i + 2 > end || !(t.kind == TokenKind::kIdent && t.text == "P" && tokens[i + 1].Is("["))) {
        continue;
      }
      double n = 0;
      if (tokens[i + 2].kind != TokenKind::kNumber ||
          !import_text::ParseDecimal(tokens[i + 2].text, &n)) {
        out->Warn(s.line, "indirect position P[" + std::string(tokens[i + 2].text) +
                              "...] cannot be followed; skipped");
        continue;
      }
      if (n != std::floor(n) || std::abs(n) > 1e9) {  // Not a position number (no int cast).
        src.Fail(s.line,
                 "P[" + Excerpt(tokens[i + 2].text) + "]: expected a whole position number");
      }
      const std::string name = "P[" + std::to_string(static_cast<int>(n)) + "]";
      if (target.empty()) target = name;
      out->AddVisit({name, 0, s.line, "", nullptr});
    }
  }
}

// Warns of extended axes (an integrated rail E1, ...) that vary or are not zero over the listed
// poses: the poses are of the arm on its carriage.
void WarnExtendedAxes(const SourceText& src, const ExtendedAxes& extended, PoseCollector* out) {
  const PoseFile& file = out->file();
  std::vector<size_t> listed;
  if (file.motion_order) {
    listed = *file.motion_order;
  } else {
    for (size_t i = 0; i < file.declared.size(); ++i) listed.push_back(i);
  }
  for (const auto& [axis, e] : extended) {
    std::map<size_t, double> value_of(e.values.begin(), e.values.end());
    std::vector<size_t> carrying;
    double low = 0.0, high = 0.0;
    for (size_t i : listed) {
      auto it = value_of.find(i);
      if (it == value_of.end()) continue;
      low = carrying.empty() ? it->second : std::min(low, it->second);
      high = carrying.empty() ? it->second : std::max(high, it->second);
      carrying.push_back(i);
    }
    if (carrying.empty() || (low == 0.0 && high == 0.0)) continue;
    const ImportedPose& first = file.declared[carrying.front()];
    const ImportedPose& last = file.declared[carrying.back()];
    const std::string unit = e.unit.empty() ? "" : " " + e.unit;
    const bool rail = Lower(e.unit) == "mm";
    out->Warn(
        src, first.line,
        (carrying.size() == 1 ? first.name + " carries"
                              : first.name + " to " + last.name + " carry") +
            " an extended axis " + axis +
            (low == high ? " of " + FormatDouble(low) + unit
                         : " from " + FormatDouble(low) + " to " + FormatDouble(high) + unit) +
            "; the poses are of the arm only unless the " + (rail ? "rail" : "extended axis") +
            " is integrated into the world frame");
  }
}

void ParseFanuc(const SourceText& original, PoseCollector* out) {
  const SourceText src(original.name(), BlankRegisterComments(original.text()));
  // Sections start at lines "/PROG", "/ATTR", "/MN", "/POS", "/END" and run to the next one.
  std::vector<std::pair<int, std::string>> sections;
  for (int l = 1; l <= src.LineCount(); ++l) {
    const std::string_view t = Trim(src.Line(l));
    if (t.size() >= 2 && t[0] == '/' && std::isalpha(static_cast<unsigned char>(t[1]))) {
      size_t e = 1;
      while (e < t.size() && std::isalpha(static_cast<unsigned char>(t[e]))) ++e;
      sections.emplace_back(l, std::string(t.substr(1, e - 1)));
    }
  }
  auto find = [&](const std::string& word, int* begin, int* end) {
    for (size_t k = 0; k < sections.size(); ++k) {
      if (sections[k].second != word) continue;
      *begin = sections[k].first + 1;
      *end = k + 1 < sections.size() ? sections[k + 1].first : src.LineCount() + 1;
      return true;
    }
    return false;
  };
  int pos_begin = 0, pos_end = 0, mn_begin = 0, mn_end = 0, prog_begin = 0, prog_end = 0;
  if (!find("POS", &pos_begin, &pos_end)) {
    src.Fail(0, find("PROG", &prog_begin, &prog_end)
                    ? "no /POS section: the program has no positions"
                    : "not a FANUC TP listing: expected /PROG, /MN and /POS sections");
  }
  auto offset = [&](int line) {
    return line <= src.LineCount() ? src.LineStart(line) : src.text().size();
  };
  ExtendedAxes extended;
  ParseFanucPositions(src, offset(pos_begin), offset(pos_end), out, &extended);
  if (find("MN", &mn_begin, &mn_end)) ParseFanucProgram(src, mn_begin, mn_end, out);
  out->Finish(/*undeclared_fails=*/true);
  WarnExtendedAxes(original, extended, out);
}

// -------------------------------------------------------------------------------------- KUKA

struct KrlField {
  double number = 0.0;
  bool is_number = false;
  std::string text;  // As written (numbers shortest-formatted).
};

// {X 1.0,Y 2.0,S 6,IPO_FRAME #BASE,POINT2[] " "}: upper-case field name -> value.
std::map<std::string, KrlField> ParseKrlAggregate(TokenCursor* c, const std::string& what) {
  std::map<std::string, KrlField> fields;
  c->Expect("{", what);
  if (c->Accept("}")) return fields;
  do {
    const std::string key = c->ExpectIdent(what + " field");
    if (c->Accept("[")) c->Expect("]", what + " " + key);
    KrlField f;
    if (c->Peek().Is("{")) {  // A nested aggregate: not needed, skipped.
      int depth = 0;
      do {
        if (c->AtEnd()) c->Fail(what + ": expected '}'");
        if (c->Peek().Is("{")) ++depth;
        if (c->Peek().Is("}")) --depth;
        c->Next();
      } while (depth > 0);
    } else if (c->Accept("#")) {
      f.text = "#" + c->ExpectIdent(what + " " + key);
    } else if (c->Peek().kind == TokenKind::kString) {
      f.text = "'" + std::string(c->Next().text) + "'";
    } else if (c->Peek().kind == TokenKind::kIdent) {
      f.text = c->ExpectIdent(what + " " + key);  // TRUE, FALSE.
    } else {
      f.number = c->ExpectNumber(what + " " + key);
      f.is_number = true;
      f.text = FormatDouble(f.number);
    }
    if (!fields.emplace(Upper(key), f).second) c->Fail(what + ": " + key + " is given twice");
  } while (c->Accept(","));
  c->Expect("}", what);
  return fields;
}

// The controller's tables of $config.dat: tool, base and load data, not poses.
bool IsKukaTable(const std::string& name) {
  static const std::set<std::string> tables = {"TOOL_DATA",         "BASE_DATA",
                                               "LOAD_DATA",         "MACHINE_DEF",
                                               "MACHINE_FRAME_DAT", "MACHINE_TOOL_DAT"};
  return tables.count(Upper(name)) > 0;
}

bool AllZero(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return v == 0.0; });
}

// Reads the declarations of a KUKA .dat into `out` (see import.h), the external axes E1..E6 into
// `extended`; returns the FDAT frames by lower-case name ("BASE_NO b, TOOL_NO t").
std::map<std::string, std::string> ParseKukaData(const SourceText& src, PoseCollector* out,
                                                 ExtendedAxes* extended) {
  LexRules rules;
  rules.line_comments = {";"};
  rules.single_quotes = true;
  const std::set<std::string> cartesian = {"E6POS", "POS", "FRAME", "E3POS"};
  const std::set<std::string> joint = {"E6AXIS", "AXIS", "E3AXIS"};
  std::map<std::string, std::string> arrays;  // Lower-case array name -> type.
  std::map<std::string, std::string> frames;  // Lower-case FDAT name -> "BASE_NO b, TOOL_NO t".
  std::vector<std::pair<std::string, int>> tables;  // Upper-case name, entries; in file order.
  int tables_line = 0;
  std::vector<std::string> placeholders;
  int placeholders_line = 0;
  for (int l = 1; l <= src.LineCount(); ++l) {
    const std::vector<Token> tokens =
        import_text::Tokenize(src, src.LineStart(l), src.LineEnd(l), rules);
    TokenCursor c(src, tokens);
    const bool decl = c.Accept("DECL");
    while (c.Accept("GLOBAL") || c.Accept("CONST")) {
    }
    std::string type, name;
    bool element = false;
    if (c.Peek().kind == TokenKind::kIdent && c.Peek(1).kind == TokenKind::kIdent) {
      type = Upper(c.Next().text);
      name = std::string(c.Next().text);
    } else if (!decl && c.Peek().kind == TokenKind::kIdent && c.Peek(1).Is("[")) {
      auto it = arrays.find(Lower(c.Peek().text));
      if (it == arrays.end() && !IsKukaTable(std::string(c.Peek().text))) continue;
      if (it != arrays.end()) type = it->second;
      name = std::string(c.Next().text);
      element = true;
    } else {
      continue;
    }
    if (IsKukaTable(name)) {  // TOOL_DATA[16], TOOL_DATA[1]={X 0,...}: skipped, counted.
      auto it = std::find_if(tables.begin(), tables.end(),
                             [&](const auto& t) { return t.first == Upper(name); });
      if (it == tables.end()) it = tables.insert(tables.end(), {Upper(name), 0});
      if (element) ++it->second;
      if (!tables_line) tables_line = l;
      continue;
    }
    if (!cartesian.count(type) && !joint.count(type) && type != "FDAT") continue;
    if (c.Peek().Is("[")) {
      if (!element) {  // DECL E6POS XPTS[10] (or [3,3]): its elements follow as XPTS[1]={...}.
        arrays[Lower(name)] = type;
        continue;
      }
      c.Next();
      std::string index;
      do {
        index += (index.empty() ? "" : ",") + std::to_string(c.ExpectInt(name + " index"));
      } while (c.Accept(","));
      c.Expect("]", name);
      name += "[" + index + "]";
    }
    if (!c.Accept("=")) continue;  // Declared without a value.
    const std::map<std::string, KrlField> fields = ParseKrlAggregate(&c, name);
    if (joint.count(type)) {
      out->Warn(l, name + " is an " + type + " (joint angles), not a Cartesian pose; skipped");
      out->Skip(name, l, "an " + type + " (joint angles), not a Cartesian pose");
      continue;
    }
    auto get = [&](const char* key) -> const KrlField* {
      auto it = fields.find(key);
      return it == fields.end() ? nullptr : &it->second;
    };
    if (type == "FDAT") {
      const KrlField* base = get("BASE_NO");
      const KrlField* tool = get("TOOL_NO");
      if (base && tool) frames[Lower(name)] = "BASE_NO " + base->text + ", TOOL_NO " + tool->text;
      continue;
    }
    ImportedPose pose;
    pose.name = name;
    pose.line = l;
    for (const char* key : {"X", "Y", "Z", "A", "B", "C"}) {
      const KrlField* f = get(key);
      if (!f || !f->is_number) {
        src.Fail(l,
                 name + ": " +
                     (f ? std::string(key) + " is not a number" : "missing " + std::string(key)) +
                     " (a " + type + " needs numbers X, Y, Z, A, B, C)");
      }
      pose.values.push_back(f->number);
    }
    if (AllZero(pose.values)) {  // Not taught yet.
      placeholders.push_back(name);
      if (!placeholders_line) placeholders_line = l;
      out->Skip(name, l, "an all-zero placeholder");
      continue;
    }
    const KrlField* s = get("S");
    const KrlField* t = get("T");
    if (s) pose.config = "S " + s->text;
    if (t) pose.config += (s ? ", T " : "T ") + t->text;
    const size_t index = out->Add(std::move(pose));
    for (const char* axis : {"E1", "E2", "E3", "E4", "E5", "E6"}) {
      const KrlField* e = get(axis);
      if (e && e->is_number) (*extended)[axis].values.emplace_back(index, e->number);
    }
  }
  if (!tables.empty()) {
    std::vector<std::string> names;
    for (const auto& [table, entries] : tables) {
      names.push_back(
          table + "[]" +
          (entries ? " (" + std::to_string(entries) + (entries == 1 ? " entry)" : " entries)")
                   : ""));
    }
    out->Warn(tables_line, NameList(names) + (tables.size() == 1 ? " is" : " are") +
                               " the controller's tool/base/load data, not poses; skipped");
  }
  if (placeholders.size() == 1) {
    out->Warn(placeholders_line,
              placeholders[0] + " is all zero, a placeholder, not a pose; skipped");
  } else if (!placeholders.empty()) {
    out->Warn(placeholders_line, std::to_string(placeholders.size()) +
                                     " all-zero positions are placeholders, not poses; skipped: " +
                                     NameList(placeholders));
  }
  return frames;
}

// The inline forms' FDAT "FP1" holds the tool and base of "XP1".
void ApplyKukaFrames(const std::map<std::string, std::string>& frames, PoseCollector* out) {
  for (ImportedPose& pose : out->declared()) {
    if (pose.name.size() < 2 || (pose.name[0] != 'X' && pose.name[0] != 'x')) continue;
    auto it = frames.find("f" + Lower(pose.name.substr(1)));
    if (it != frames.end()) pose.frame = it->second;
  }
}

void ParseKuka(const SourceText& src, PoseCollector* out) {
  ExtendedAxes extended;
  const std::map<std::string, std::string> frames = ParseKukaData(src, out, &extended);
  out->Finish(false);
  ApplyKukaFrames(frames, out);
  WarnExtendedAxes(src, extended, out);
  if (out->declared().size() > 1) {
    out->Warn(0,
              "the poses are listed in declaration order, which need not be the order the "
              "robot visited them; give the program's .src (with this .dat beside it) to follow "
              "its motions");
  }
}

// HOME, XHOME, XHOME2: the home positions, axis-space targets.
bool IsKukaHome(const std::string& name) {
  std::string n = Upper(name);
  if (!n.empty() && n[0] == 'X') n = n.substr(1);
  if (n.rfind("HOME", 0) != 0) return false;
  return std::all_of(n.begin() + 4, n.end(),
                     [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)) != 0; });
}

// The target of a KRL motion, tokens [r) of the statement at `line`: a visit, or a warning.
void KukaTarget(const SourceText& src, const std::vector<Token>& tokens, Range r, int line,
                const std::string& motion, const SourceText* dat, PoseCollector* out) {
  // Approximation after the target: PTP XP1 C_PTP, LIN P2 C_DIS.
  while (r.end > r.begin + 1 && tokens[r.end - 1].kind == TokenKind::kIdent &&
         Upper(tokens[r.end - 1].text).rfind("C_", 0) == 0) {
    --r.end;
  }
  if (r.empty()) src.Fail(line, motion + ": expected a target");
  const Token& first = tokens[r.begin];
  const std::string text = Excerpt(TokensText(tokens, r));
  const std::string expression =
      motion + " to the expression '" + text + "', not to a declared position; skipped";
  if (first.Is("{")) {
    TokenCursor c(src, tokens, r.begin);
    const std::string name = out->InlineName(line);
    const std::map<std::string, KrlField> fields = ParseKrlAggregate(&c, motion + " target");
    if (c.position() != r.end) {
      out->Warn(line, expression);
      return;
    }
    for (const auto& field : fields) {
      const std::string& key = field.first;
      if (key.size() >= 2 && key[0] == 'A' && std::isdigit(static_cast<unsigned char>(key[1]))) {
        out->Warn(line, motion + " to {" + key +
                            " ...}: an axis-space target (joint angles), not a Cartesian pose; "
                            "skipped");
        return;
      }
    }
    ImportedPose pose;
    pose.name = name;
    pose.line = line;
    for (const char* key : {"X", "Y", "Z", "A", "B", "C"}) {
      auto it = fields.find(key);
      if (it == fields.end() || !it->second.is_number) {
        out->Warn(line, motion + " to '" + text +
                            "': without all of X, Y, Z, A, B, C the rest is the current "
                            "position's, not known here; skipped");
        return;
      }
      pose.values.push_back(it->second.number);
    }
    if (AllZero(pose.values)) {
      out->Warn(line, motion + " to an all-zero position, a placeholder, not a pose; skipped");
      return;
    }
    if (auto s = fields.find("S"); s != fields.end()) pose.config = "S " + s->second.text;
    if (auto t = fields.find("T"); t != fields.end()) {
      pose.config += (pose.config.empty() ? "T " : ", T ") + t->second.text;
    }
    const size_t index = out->Add(std::move(pose));
    out->AddVisit({"", index, line, "", nullptr});
    return;
  }
  if (first.Is("$")) {
    out->Warn(line, motion + " to the system variable " + text +
                        ", which is set at run time (an axis-space or current position), not a "
                        "pose of this program; skipped");
    return;
  }
  if (first.kind != TokenKind::kIdent) {
    out->Warn(line, expression);
    return;
  }
  std::string name(first.text);
  size_t k = r.begin + 1;
  if (k < r.end && tokens[k].Is("[")) {  // XPTS[2], GRID[1,2]
    const size_t close = MatchingClose(tokens, k, r.end);
    std::string index;
    bool constant = close < r.end;
    for (size_t j = k + 1; j < close && constant; ++j) {
      double v = 0.0;
      if (tokens[j].Is(",")) {
        index += ",";
      } else if (tokens[j].kind == TokenKind::kNumber &&
                 import_text::ParseDecimal(tokens[j].text, &v) && v == std::floor(v) &&
                 std::abs(v) <= 1e9) {
        index += std::to_string(static_cast<int>(v));
      } else {
        constant = false;
      }
    }
    if (!constant) {
      out->Warn(line, motion + " to '" + text +
                          "': an element chosen at run time cannot be followed; skipped");
      return;
    }
    name += "[" + index + "]";
    k = close + 1;
  }
  if (k != r.end) {  // XP1:{X 10} (geometric operator), XP1.X ...
    out->Warn(line, expression);
    return;
  }
  if (out->Has(name) || out->IsSkipped(name)) {
    out->AddVisit({name, 0, line, "", nullptr});
  } else if (IsKukaHome(name)) {
    out->Warn(line, motion + " " + name +
                        ": the home position, an axis-space target (joint angles), not a "
                        "Cartesian pose; skipped");
  } else if (dat) {
    src.Fail(line, motion + " " + name + ": " + name + " is not declared in " + dat->name() +
                       " (nor inline)");
  } else {
    src.Fail(line, motion + " " + name + ": " + name +
                       " is not inline and no .dat was read with this program (expected " +
                       fs::path(src.name()).stem().string() + ".dat beside it)");
  }
}

// A KUKA .src: the positions of `dat` (the .dat beside it, if any) in the order of its motion
// statements, one a line (KRL), in file order.
void ParseKukaProgram(const SourceText& src, const SourceText* dat, PoseCollector* out) {
  std::map<std::string, std::string> frames;
  ExtendedAxes extended;
  if (dat) {
    out->SetSource(*dat);
    frames = ParseKukaData(*dat, out, &extended);
    out->SetSource(src);
    out->SetDeclarationsPlace(dat->name());
  }
  LexRules rules;
  rules.line_comments = {";"};  // Also the ;FOLD lines: the statements inside them count.
  rules.single_quotes = true;
  static const std::set<std::string> motions = {"PTP",  "LIN",   "CIRC", "SPTP",
                                                "SLIN", "SCIRC", "SPL"};
  std::vector<std::pair<int, std::string>> routines;  // DEF lines: (line, name).
  for (int l = 1; l <= src.LineCount(); ++l) {
    const std::vector<Token> tokens =
        import_text::Tokenize(src, src.LineStart(l), src.LineEnd(l), rules);
    if (tokens[0].kind != TokenKind::kIdent) continue;
    {
      const size_t at = tokens[0].Is("GLOBAL") ? 1 : 0;
      if (at + 1 < tokens.size() && (tokens[at].Is("DEF") || tokens[at].Is("DEFFCT"))) {
        // DEFFCT has a return type before its name.
        const size_t name = tokens[at].Is("DEFFCT") ? at + 2 : at + 1;
        routines.emplace_back(l, name < tokens.size() ? tokens[name].text : std::string("?"));
      }
    }
    const std::string motion = Upper(tokens[0].text);
    const bool relative = motion.size() > 4 && motion.compare(motion.size() - 4, 4, "_REL") == 0 &&
                          motions.count(motion.substr(0, motion.size() - 4));
    if (!relative && !motions.count(motion)) continue;
    out->SawMotion();
    if (relative) {
      out->Warn(l, motion + " is a relative motion, not to a pose; skipped");
      continue;
    }
    size_t end = tokens.size() - 1;
    for (size_t k = 1; k < end; ++k) {
      if (tokens[k].Is("WITH")) end = k;  // SPTP XP1 WITH $VEL_AXIS[1] = ...
    }
    const std::vector<Range> args = SplitArguments(tokens, {1, end});
    const bool circular = motion == "CIRC" || motion == "SCIRC";
    const size_t wanted = circular ? 2 : 1;
    if (args.size() < wanted || args[0].empty()) {
      src.Fail(l, motion + ": expected " +
                      (circular ? "an auxiliary point and an end point" : "a target"));
    }
    for (size_t k = 0; k < wanted; ++k) {
      if (circular && k == 1 && args.size() > 2 && !args[2].empty() &&
          tokens[args[2].begin].Is("CA")) {
        out->Warn(l, motion + " with CA (a circular angle) ends where the angle says, not at '" +
                         Excerpt(TokensText(tokens, args[1])) + "'; the end point is skipped");
        continue;
      }
      KukaTarget(src, tokens, args[k], l, motion, dat, out);
    }
  }
  if (routines.size() > 1) {
    // Local subroutines: their motions are read where they are written, not where they are
    // called; the two agree only if the main routine calls them once each, in file order.
    std::string names;
    for (size_t k = 1; k < routines.size() && k <= 5; ++k) {
      names += (k > 1 ? ", " : "") + routines[k].second + " (line " +
               std::to_string(routines[k].first) + ")";
    }
    if (routines.size() > 6) names += " and " + std::to_string(routines.size() - 6) + " more";
    out->Warn(routines[0].first,
              std::to_string(routines.size() - 1) + " local subroutine" +
                  (routines.size() > 2 ? "s" : "") + " after " + routines[0].second + ": " + names +
                  "; their motions are listed in file order, which is the robot's order only if "
                  "they are called once each, in that order: check the pairing");
  }
  out->Finish(/*undeclared_fails=*/true);
  ApplyKukaFrames(frames, out);
  if (dat) WarnExtendedAxes(*dat, extended, out);
}

// -------------------------------------------------------------------------------------- RAPID

// [[x,y,z],[q1,q2,q3,q4],[cf1,cf4,cf6,cfx],[eax_a,...]] -> x y z q1 q2 q3 q4 (q1 is the scalar).
ImportedPose RobtargetPose(const SourceText& src, const ValueList& v, const std::string& name) {
  if (v.lists.size() != 4 || v.lists[0].numbers.size() != 3 || v.lists[1].numbers.size() != 4 ||
      v.lists[2].numbers.size() != 4) {
    src.Fail(v.line, name +
                         ": expected a robtarget [[x,y,z],[q1,q2,q3,q4],[cf1,cf4,cf6,cfx],"
                         "[eax_a,...]]");
  }
  ImportedPose pose;
  pose.name = name;
  pose.line = v.line;
  pose.values = v.lists[0].numbers;
  pose.values.insert(pose.values.end(), v.lists[1].numbers.begin(), v.lists[1].numbers.end());
  pose.config = JoinNumbers(v.lists[2].numbers);
  return pose;
}

// Adds the robtarget `v` as `name`, its external axes in use (not 9E9) to `extended`; returns
// its index.
size_t AddRobtarget(const SourceText& src, const ValueList& v, const std::string& name,
                    PoseCollector* out, ExtendedAxes* extended) {
  const size_t index = out->Add(RobtargetPose(src, v, name));
  const std::vector<double>& axes = v.lists[3].numbers;
  for (size_t k = 0; k < axes.size() && k < 6; ++k) {
    if (std::abs(axes[k]) < 8.9e9) {
      (*extended)[std::string("eax_") + static_cast<char>('a' + k)].values.emplace_back(index,
                                                                                        axes[k]);
    }
  }
  return index;
}

// "robtarget NAME[{n}] := VALUE" starting at tokens[i] == robtarget; returns the next index.
size_t ParseRobtargetDeclaration(const SourceText& src, const std::vector<Token>& tokens, size_t i,
                                 PoseCollector* out, ExtendedAxes* extended) {
  TokenCursor c(src, tokens, i + 1);
  const int line = c.Line();
  const std::string name = c.ExpectIdent("robtarget");
  std::vector<int> dims;
  if (c.Accept("{")) {
    do {
      dims.push_back(c.ExpectInt(name + " array size"));
    } while (c.Accept(","));
    c.Expect("}", name);
  }
  if (!(c.Peek().Is(":") && c.Peek(1).Is("="))) return c.position();  // No value (or a parameter).
  c.Next();
  c.Next();
  const ValueList value = ParseValueList(&c, name);
  if (dims.empty()) {
    AddRobtarget(src, value, name, out, extended);
  } else if (dims.size() == 1) {
    if (static_cast<int>(value.lists.size()) != dims[0]) {
      src.Fail(line, name + ": declared with " + std::to_string(dims[0]) + " elements, given " +
                         std::to_string(value.lists.size()));
    }
    for (size_t k = 0; k < value.lists.size(); ++k) {
      AddRobtarget(src, value.lists[k], name + "{" + std::to_string(k + 1) + "}", out, extended);
    }
  } else {
    out->Warn(line, name + ": multi-dimensional robtarget arrays are not supported; skipped");
  }
  return c.position();
}

// How a RAPID motion instruction takes its robtargets (positional arguments, the \switches
// not counted).
struct RapidMotion {
  size_t first_target = 0;  // SearchL/SearchC: 2 (Signal, SearchPoint come first).
  size_t targets = 1;       // C forms: 2, the circle point then the end point.
  int tool = -1;            // Index of the tool argument; -1: the last one.
  bool search = false;
};

// MoveL/MoveJ/MoveC and their DO/AO/GO/Sync forms, Trigg*, Arc*, Search*, Spot*, Disp*, Paint*,
// Cap*, ContactL; nullopt for any other instruction.
std::optional<RapidMotion> RapidMotionOf(const std::string& lower) {
  struct Family {
    const char* prefix;
    const char* kinds;  // The letters after the prefix: l(inear), j(oint), c(ircular).
    std::vector<std::string> suffixes;
  };
  static const Family families[] = {
      {"move", "ljc", {"", "do", "ao", "go", "sync"}},
      {"trigg", "ljc", {"", "ios"}},
      {"arc", "lc", {"", "start", "end", "1", "2"}},
      {"search", "lc", {""}},
      {"spot", "lj", {""}},
      {"spotm", "lj", {""}},
      {"disp", "lc", {""}},
      {"paint", "lc", {""}},
      {"cap", "lc", {""}},
      {"contact", "l", {""}},
  };
  for (const Family& f : families) {
    const size_t n = std::string_view(f.prefix).size();
    if (lower.size() <= n || lower.compare(0, n, f.prefix) != 0) continue;
    const char kind = lower[n];
    if (std::string_view(f.kinds).find(kind) == std::string_view::npos) continue;
    const std::string suffix = lower.substr(n + 1);
    if (std::find(f.suffixes.begin(), f.suffixes.end(), suffix) == f.suffixes.end()) continue;
    RapidMotion m;
    m.targets = kind == 'c' ? 2 : 1;
    m.search = std::string_view(f.prefix) == "search";
    m.first_target = m.search ? 2 : 0;
    if (std::string_view(f.prefix) == "move") m.tool = kind == 'c' ? 4 : 3;
    return m;
  }
  return std::nullopt;
}

// Instructions that name robtargets but move nowhere: output, data, tool calibration, and the
// program displacements (warned).
bool IsRapidDataInstruction(const std::string& lower) {
  static const std::set<std::string> names = {
      "tpwrite",    "write",    "writebin",      "writeanybin",   "readanybin", "getdataval",
      "setdataval", "errwrite", "stooltcpcalib", "stoolrotcalib", "pdispon",    "pdispset"};
  return names.count(lower) > 0;
}

// [[x,y,z],[q1,q2,q3,q4],[...],[...]] in tokens [r), by its shape (the numbers are checked when
// it is read).
bool IsRobtargetLiteral(const std::vector<Token>& tokens, Range r) {
  auto bracketed = [&](Range p) {
    return !p.empty() && tokens[p.begin].Is("[") &&
           MatchingClose(tokens, p.begin, p.end) == p.end - 1;
  };
  if (!bracketed(r)) return false;
  const std::vector<Range> parts = SplitArguments(tokens, {r.begin + 1, r.end - 1});
  if (parts.size() != 4) return false;
  for (size_t k = 0; k < parts.size(); ++k) {
    if (!bracketed(parts[k])) return false;
    const size_t count = SplitArguments(tokens, {parts[k].begin + 1, parts[k].end - 1}).size();
    if ((k == 0 && count != 3) || (k == 1 && count != 4)) return false;
  }
  return true;
}

// RAPID: statements in order; the instructions that take robtargets give the motion order.
class RapidParser {
 public:
  RapidParser(const SourceText& src, PoseCollector* out) : src_(src), out_(out) {
    LexRules rules;
    rules.line_comments = {"!"};
    tokens_ = import_text::Tokenize(src, 0, src.text().size(), rules);
    // Every name declared as a robtarget (with a value or not, parameters too), to tell a
    // robtarget argument of any instruction from other data.
    for (size_t i = 0; i + 1 < tokens_.size(); ++i) {
      if (tokens_[i].Is("robtarget") && tokens_[i + 1].kind == TokenKind::kIdent) {
        robtargets_.emplace(Lower(tokens_[i + 1].text), src.LineAt(tokens_[i + 1].offset));
      }
    }
  }

  void Parse() {
    for (size_t i = 0; i + 1 < tokens_.size();) i = std::max(Statement(i), i + 1);
    for (const auto& [name, line] : robtargets_) {
      if (!out_->Has(name)) {
        out_->Skip(name, line,
                   "a robtarget without a value in this file (a parameter, or set at run time)");
      }
    }
    out_->Finish(false);
    WarnExtendedAxes(src_, extended_, out_);
  }

 private:
  bool Word(size_t i, std::initializer_list<const char*> words) const {
    for (const char* w : words) {
      if (tokens_[i].kind == TokenKind::kIdent && tokens_[i].Is(w)) return true;
    }
    return false;
  }

  // Keywords that begin or end a block: never inside a simple statement.
  bool IsBlockWord(size_t i) const {
    return Word(
        i, {"endif",     "else",     "elseif",  "endwhile",  "endfor", "endtest", "case", "default",
            "endproc",   "endfunc",  "endtrap", "endmodule", "proc",   "func",    "trap", "module",
            "endrecord", "backward", "undo",    "error",     "const",  "var",     "pers"});
  }

  // The ';' ending the statement whose tokens continue at `from`, or the first block keyword
  // (a missing ';'), or the end.
  size_t End(size_t from) const {
    for (size_t k = from; k + 1 < tokens_.size(); ++k) {
      if (tokens_[k].Is(";") || IsBlockWord(k)) return k;
    }
    return tokens_.size() - 1;
  }
  size_t After(size_t end) const { return tokens_[end].Is(";") ? end + 1 : end; }

  // The statement at tokens_[i]; returns where the next one starts.
  size_t Statement(size_t i) {
    const Token& t = tokens_[i];
    if (t.Is("%")) {
      if (tokens_[i + 1].Is("%") && tokens_[i + 2].Is("%")) {  // A .prg's %%% header %%%.
        for (size_t k = i + 3; k + 2 < tokens_.size(); ++k) {
          if (tokens_[k].Is("%") && tokens_[k + 1].Is("%") && tokens_[k + 2].Is("%")) return k + 3;
        }
        return tokens_.size() - 1;
      }
      return After(End(i + 1));  // %"routine"% arguments; late binding.
    }
    if (t.kind != TokenKind::kIdent) return i + 1;
    if (Word(i, {"local", "task"})) return i + 1;
    if (Word(i, {"const", "var", "pers"})) {
      size_t j = i + 1;
      if (tokens_[j].Is("robtarget") && tokens_[j + 1].kind == TokenKind::kIdent) {
        j = ParseRobtargetDeclaration(src_, tokens_, j, out_, &extended_);
      }
      return After(End(j));
    }
    if (Word(i, {"module", "proc", "func", "trap"})) {  // The header line, with (parameters).
      const int line = src_.LineAt(t.offset);
      size_t j = i + 1;
      while (j + 1 < tokens_.size() && src_.LineAt(tokens_[j].offset) == line &&
             !tokens_[j].Is("(")) {
        ++j;
      }
      return tokens_[j].Is("(") ? MatchingClose(tokens_, j, tokens_.size() - 1) + 1 : j;
    }
    if (Word(i, {"record"})) {
      for (size_t k = i + 1; k + 1 < tokens_.size(); ++k) {
        if (Word(k, {"endrecord"})) return k + 1;
      }
      return tokens_.size() - 1;
    }
    if (Word(i, {"if", "elseif", "while", "for"})) {
      const size_t end = End(i + 1);
      for (size_t k = i + 1; k < end; ++k) {
        if (Word(k, {"then", "do"})) return k + 1;
      }
      // A compact IF: IF condition instruction;
      for (size_t m = i + 2; m < end; ++m) {
        if (IsInstructionAfterCondition(m)) {
          Instruction(m, end);
          break;
        }
      }
      return After(end);
    }
    if (Word(i, {"test"})) {  // TEST expression, to the end of its line.
      const int line = src_.LineAt(t.offset);
      size_t j = i + 1;
      while (j + 1 < tokens_.size() && src_.LineAt(tokens_[j].offset) == line) ++j;
      return j;
    }
    if (Word(i, {"case", "default"})) {
      const size_t end = End(i + 1);
      for (size_t k = i + 1; k < end; ++k) {
        if (tokens_[k].Is(":") && !tokens_[k + 1].Is("=")) return k + 1;
      }
      return After(end);
    }
    if (Word(i, {"error"}) && tokens_[i + 1].Is("(")) {
      return MatchingClose(tokens_, i + 1, tokens_.size() - 1) + 1;
    }
    if (IsBlockWord(i)) return i + 1;
    if (Word(i, {"return", "goto", "raise", "connect", "exit", "retry", "trynext"})) {
      return After(End(i + 1));
    }
    if (tokens_[i + 1].Is(":") && !tokens_[i + 2].Is("=")) return i + 2;  // A label.
    const size_t end = End(i + 1);
    if (IsAssignment(i)) {
      if (robtargets_.count(Lower(t.text))) {
        out_->Warn(src_.LineAt(t.offset),
                   std::string(t.text) +
                       " is assigned here: moves to it after this need not go to its declared "
                       "value");
      }
      return After(end);
    }
    if (!tokens_[i + 1].Is("(")) Instruction(i, end);
    return After(end);
  }

  // name, name{i}, name.field ... followed by :=
  bool IsAssignment(size_t i) const {
    size_t k = i + 1;
    while (k + 1 < tokens_.size()) {
      if (tokens_[k].Is("{")) {
        k = MatchingClose(tokens_, k, tokens_.size() - 1) + 1;
      } else if (tokens_[k].Is(".") && tokens_[k + 1].kind == TokenKind::kIdent) {
        k += 2;
      } else {
        break;
      }
    }
    return k + 1 < tokens_.size() && tokens_[k].Is(":") && tokens_[k + 1].Is("=");
  }

  // In "IF di1 = 1 MoveL p1, ...;", the instruction's name: an identifier after an operand.
  bool IsInstructionAfterCondition(size_t m) const {
    auto operator_word = [&](size_t k) {
      return Word(k, {"and", "or", "xor", "not", "div", "mod"});
    };
    if (tokens_[m].kind != TokenKind::kIdent || operator_word(m)) return false;
    const Token& p = tokens_[m - 1];
    return (p.kind == TokenKind::kIdent && !operator_word(m - 1)) || p.kind == TokenKind::kNumber ||
           p.kind == TokenKind::kString || p.Is(")") || p.Is("]") || p.Is("}");
  }

  // name{n} or name (tokens [r), the \options cut off) when the name is a declared robtarget.
  bool IsRobtargetName(Range r) const {
    const size_t n = r.end - r.begin;
    const Token& first = tokens_[r.begin];
    if (first.kind != TokenKind::kIdent || !robtargets_.count(Lower(first.text))) return false;
    return n == 1 ||
           (n == 4 && tokens_[r.begin + 1].Is("{") &&
            tokens_[r.begin + 2].kind == TokenKind::kNumber && tokens_[r.begin + 3].Is("}"));
  }

  Range CutOptions(Range r) const {
    for (size_t j = r.begin; j < r.end; ++j) {
      if (tokens_[j].Is("\\")) r.end = j;  // p10\ID:=5
    }
    return r;
  }

  // The instruction at tokens_[i], its ';' (or end) at tokens_[end].
  void Instruction(size_t i, size_t end) {
    const std::string name(tokens_[i].text);
    const std::string lower = Lower(name);
    const int line = src_.LineAt(tokens_[i].offset);
    std::vector<Range> positional;
    for (const Range& a : SplitArguments(tokens_, {i + 1, end})) {
      if (!a.empty() && !tokens_[a.begin].Is("\\")) positional.push_back(a);  // Not \Conc.
    }
    if (IsRapidDataInstruction(lower)) {
      if (lower == "pdispon" || lower == "pdispset") {
        out_->Warn(line, name +
                             " sets a program displacement: the moves after it do not go to "
                             "their robtargets' declared values");
      }
      return;
    }
    const std::optional<RapidMotion> motion = RapidMotionOf(lower);
    std::vector<size_t> targets;
    if (motion) {
      out_->SawMotion();
      for (size_t k = 0; k < motion->targets; ++k) targets.push_back(motion->first_target + k);
    } else {
      for (size_t k = 0; k < 2 && k < positional.size(); ++k) {
        const Range r = CutOptions(positional[k]);
        if (!r.empty() && (IsRobtargetName(r) || IsRobtargetLiteral(tokens_, r))) {
          targets.push_back(k);
        }
      }
    }
    const std::string frame = motion ? Frame(*motion, positional, i, end) : "";
    for (size_t k : targets) {
      if (k < positional.size()) Target(name, CutOptions(positional[k]), line, frame);
    }
    // Robtargets named elsewhere in the arguments (an expression, a later argument).
    for (size_t k = 0; k < positional.size(); ++k) {
      if (std::find(targets.begin(), targets.end(), k) != targets.end()) continue;
      if (motion && motion->search && k == 1) continue;  // The SearchPoint: an output.
      for (size_t j = positional[k].begin; j < positional[k].end; ++j) {
        if (tokens_[j].kind == TokenKind::kIdent && robtargets_.count(Lower(tokens_[j].text)) &&
            !(j > positional[k].begin && tokens_[j - 1].Is("."))) {
          out_->Warn(line, name + " names the robtarget " + std::string(tokens_[j].text) + " in '" +
                               Excerpt(TokensText(tokens_, positional[k])) +
                               "', which is not read as a target; skipped");
          break;
        }
      }
    }
    const size_t to_point = motion ? motion->first_target + motion->targets - 1 : 0;
    if (motion && motion->search && to_point < positional.size()) {
      out_->Warn(line, name + " is a search: the robot stops where the signal changes (stored in " +
                           Excerpt(TokensText(tokens_, positional[1])) + "), not necessarily at " +
                           Excerpt(TokensText(tokens_, CutOptions(positional[to_point]))) +
                           ", which is listed");
    }
  }

  // "tool, wobj" of a motion: its tool argument and \WObj (wobj0 if none).
  std::string Frame(const RapidMotion& motion, const std::vector<Range>& positional, size_t i,
                    size_t end) const {
    const size_t last_target = motion.first_target + motion.targets - 1;
    const size_t tool = motion.tool >= 0 ? static_cast<size_t>(motion.tool) : positional.size() - 1;
    if (positional.empty() || tool >= positional.size() || tool <= last_target ||
        tokens_[positional[tool].begin].kind != TokenKind::kIdent) {
      return "";
    }
    std::string wobj = "wobj0";
    for (size_t k = i; k + 4 < end; ++k) {
      if (tokens_[k].Is("\\") && tokens_[k + 1].Is("WObj") && tokens_[k + 2].Is(":") &&
          tokens_[k + 3].Is("=")) {
        wobj = std::string(tokens_[k + 4].text);
      }
    }
    return std::string(tokens_[positional[tool].begin].text) + ", " + wobj;
  }

  void Target(const std::string& instruction, Range target, int line, const std::string& frame) {
    const size_t n = target.end - target.begin;
    const Token& first = tokens_[target.begin];
    if (n == 1 && first.kind == TokenKind::kIdent) {
      out_->AddVisit({std::string(first.text), 0, line, frame, nullptr});
    } else if (n == 4 && first.kind == TokenKind::kIdent && tokens_[target.begin + 1].Is("{") &&
               tokens_[target.begin + 2].kind == TokenKind::kNumber &&
               tokens_[target.begin + 3].Is("}")) {
      out_->AddVisit(
          {std::string(first.text) + "{" + std::string(tokens_[target.begin + 2].text) + "}", 0,
           line, frame, nullptr});
    } else if (n > 0 && first.Is("[")) {
      TokenCursor c(src_, tokens_, target.begin);
      const ValueList v = ParseValueList(&c, "inline target");
      const size_t index = AddRobtarget(src_, v, out_->InlineName(v.line), out_, &extended_);
      out_->AddVisit({"", index, line, frame, nullptr});
    } else {
      out_->Warn(line, instruction + " moves to an expression '" +
                           Excerpt(TokensText(tokens_, target)) +
                           "', not to a declared robtarget; skipped");
    }
  }

  const SourceText& src_;
  PoseCollector* out_;
  std::vector<Token> tokens_;
  std::map<std::string, int> robtargets_;  // Lower-case name -> line of its declaration.
  ExtendedAxes extended_;
};

void ParseRapid(const SourceText& src, PoseCollector* out) { RapidParser(src, out).Parse(); }

// ---------------------------------------------------------------------------------------- UR

bool IsPoseLiteral(const std::vector<Token>& tokens, size_t i) {
  return i + 1 < tokens.size() && tokens[i].kind == TokenKind::kIdent && tokens[i].text == "p" &&
         tokens[i + 1].Is("[");
}

class UrParser {
 public:
  UrParser(const SourceText& src, PoseCollector* out) : src_(src), out_(out) {
    LexRules rules;
    rules.line_comments = {"#"};
    rules.single_quotes = true;
    tokens_ = import_text::Tokenize(src, 0, src.text().size(), rules);
  }

  void Parse() {
    struct Call {
      std::string name;
      bool def;  // The parameter list of a def.
    };
    std::vector<Call> calls;  // Enclosing calls at the current token.
    for (size_t i = 0; i + 1 < tokens_.size();) {
      const Token& t = tokens_[i];
      if (IsPoseLiteral(tokens_, i)) {
        const Token* prev = i > 0 ? &tokens_[i - 1] : nullptr;
        const int line = src_.LineAt(t.offset);
        if (!calls.empty()) {  // An argument, a keyword argument or a default argument.
          out_->Warn(line, calls.back().def
                               ? "p[...] as a default argument of def " + calls.back().name +
                                     "(...) is not a robot pose; ignored"
                               : "p[...] inside " + calls.back().name +
                                     "(...) is not a robot pose; ignored");
          i = MatchingClose(tokens_, i + 1, tokens_.size()) + 1;
        } else if (prev && prev->Is("=") && i >= 2 && tokens_[i - 2].kind == TokenKind::kIdent) {
          i = AddLiteral(i, std::string(tokens_[i - 2].text));
        } else if (!prev || src_.LineAt(prev->offset) < line) {
          i = AddLiteral(i, "");
        } else {
          out_->Warn(line, "p[...] in an expression is not a robot pose; ignored");
          i = MatchingClose(tokens_, i + 1, tokens_.size()) + 1;
        }
        continue;
      }
      if (t.kind == TokenKind::kIdent && tokens_[i + 1].Is("(") && IsMove(t)) {
        i = ParseMove(i);
        continue;
      }
      if (t.Is("(")) {
        calls.push_back(
            {i > 0 ? std::string(tokens_[i - 1].text) : "", i >= 2 && tokens_[i - 2].Is("def")});
      }
      if (t.Is(")") && !calls.empty()) calls.pop_back();
      ++i;
    }
    out_->Finish(false);
  }

 private:
  static bool IsMove(const Token& t) {
    return t.Is("movej") || t.Is("movel") || t.Is("movep") || t.Is("movec");
  }

  // Whether the p[...] whose '[' is at tokens_[open] is computed at run time: an element that
  // is a name (p[frame[0], ...]), a call or arithmetic (p[0.1 * k, ...]). Malformed literals
  // (nan, a missing ']') are not: reading them says what is wrong.
  bool IsComputed(size_t open) const {
    const size_t close = MatchingClose(tokens_, open, tokens_.size());
    if (close + 1 >= tokens_.size()) return false;  // Unbalanced.
    for (size_t k = open + 1; k < close; ++k) {
      if (tokens_[k].Is("-") || tokens_[k].Is("+")) ++k;
      const Token& e = tokens_[k];
      if (e.Is("(")) return true;
      if (e.kind == TokenKind::kIdent) {
        const std::string w = Lower(e.text);
        return w != "nan" && w != "inf" && w != "infinity";
      }
      if (e.kind != TokenKind::kNumber) return false;
      const Token& after = tokens_[k + 1];
      if (after.Is("*") || after.Is("/") || after.Is("+") || after.Is("-")) return true;
      if (!after.Is(",")) return false;
      ++k;
    }
    return false;
  }

  // Adds the literal p[...] at tokens_[i] (named `name`, or pose_N); returns the index after its
  // ']'. A p[...] computed at run time or all zero (a placeholder) is skipped with a warning;
  // `index` is then left empty.
  size_t AddLiteral(size_t i, const std::string& name, std::optional<size_t>* index = nullptr) {
    const int line = src_.LineAt(tokens_[i].offset);
    const std::string label = name.empty() ? "p[...]" : name + " = p[...]";
    if (IsComputed(i + 1)) {
      const size_t close = MatchingClose(tokens_, i + 1, tokens_.size());
      out_->Warn(line, label + " is computed at run time ('" +
                           Excerpt(TokensText(tokens_, {i, close + 1})) +
                           "'), not a literal pose; skipped");
      if (!name.empty()) out_->Skip(name, line, "computed at run time");
      return close + 1;
    }
    TokenCursor c(src_, tokens_, i + 1);
    ImportedPose pose;
    pose.line = c.Line();
    pose.name = name.empty() ? "pose_" + std::to_string(unnamed_ + 1) : name;
    const ValueList v = ParseValueList(&c, pose.name);
    if (v.numbers.size() != 6) {
      src_.Fail(pose.line, pose.name + ": expected p[x, y, z, rx, ry, rz] (6 numbers), got " +
                               std::to_string(v.lists.empty() ? v.numbers.size() : 0) + " numbers");
    }
    if (AllZero(v.numbers)) {
      out_->Warn(pose.line, label + " is all zero, a placeholder, not a pose; skipped");
      if (!name.empty()) out_->Skip(name, pose.line, "an all-zero placeholder");
      return c.position();
    }
    if (name.empty()) ++unnamed_;
    pose.values = v.numbers;
    const size_t added = out_->Add(std::move(pose));
    if (index) *index = added;
    return c.position();
  }

  // movel(target, a=..., v=...) at tokens_[i]; returns the index after its ')'.
  size_t ParseMove(size_t i) {
    const size_t close = MatchingClose(tokens_, i + 1, tokens_.size());
    const int line = src_.LineAt(tokens_[i].offset);
    out_->SawMotion();
    std::vector<Range> positional;
    for (const Range& a : SplitArguments(tokens_, {i + 2, close})) {
      if (!(a.end > a.begin + 1 && tokens_[a.begin + 1].Is("="))) positional.push_back(a);
    }
    const size_t wanted = tokens_[i].Is("movec") ? 2 : 1;
    for (size_t k = 0; k < wanted && k < positional.size(); ++k) Target(positional[k], line);
    return close + 1;
  }

  void Target(Range r, int line) {
    const Token& first = tokens_[r.begin];
    if (r.end == r.begin + 1 && first.kind == TokenKind::kIdent) {
      out_->AddVisit({std::string(first.text), 0, line, "", nullptr});
    } else if (IsPoseLiteral(tokens_, r.begin)) {
      std::optional<size_t> index;
      AddLiteral(r.begin, "", &index);
      if (index) out_->AddVisit({"", *index, line, "", nullptr});
    } else if (first.Is("get_inverse_kin") && tokens_[r.begin + 1].Is("(")) {
      const size_t close = MatchingClose(tokens_, r.begin + 1, r.end);
      const std::vector<Range> args = SplitArguments(tokens_, {r.begin + 2, close});
      if (!args.empty()) Target(args[0], line);
    } else if (first.Is("[")) {
      out_->Warn(line, "a move to joint positions [...] is not a pose; skipped");
    } else {
      out_->Warn(line, "a move to the expression '" + Excerpt(TokensText(tokens_, r)) +
                           "', not to a pose variable; skipped");
    }
  }

  const SourceText& src_;
  PoseCollector* out_;
  std::vector<Token> tokens_;
  int unnamed_ = 0;
};

// --------------------------------------------------------------------------------------- CSV

struct CsvLayout {
  PoseConvention convention;
  std::vector<std::string> names;  // Lower case, in convention order.
  std::string units;               // Units the layout implies ("m" for RTDE), or empty.
  bool rx_ry_rz = false;           // x y z rx ry rz: UR (radians) or Staubli (degrees).
};

const std::vector<CsvLayout>& CsvLayouts() {
  static const std::vector<CsvLayout> layouts = [] {
    std::vector<CsvLayout> l = {
        {PoseConvention::kKukaXyzabc, {"x", "y", "z", "a", "b", "c"}, "", false},
        {PoseConvention::kFanucXyzwpr, {"x", "y", "z", "w", "p", "r"}, "", false},
        {PoseConvention::kXyzQuatWxyz, {"x", "y", "z", "qw", "qx", "qy", "qz"}, "", false},
        {PoseConvention::kXyzQuatWxyz, {"x", "y", "z", "q1", "q2", "q3", "q4"}, "", false},
        {PoseConvention::kXyzRotvec, {"x", "y", "z", "rx", "ry", "rz"}, "", true},
    };
    CsvLayout matrix{PoseConvention::kMatrix, {}, "", false};
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c)
        matrix.names.push_back("m" + std::to_string(r * 10 + c + 100).substr(1));
    }
    l.push_back(matrix);
    for (const char* prefix : {"actual_tcp_pose_", "target_tcp_pose_"}) {
      CsvLayout rtde{PoseConvention::kXyzRotvec, {}, "m", false};
      for (int k = 0; k < 6; ++k) rtde.names.push_back(prefix + std::to_string(k));
      l.push_back(rtde);
    }
    return l;
  }();
  return layouts;
}

void ParseCsv(const SourceText& src, const PoseImportOptions& options, PoseFile* file,
              PoseCollector* out) {
  int first = 1;
  while (first <= src.LineCount() && import_text::IsCsvCommentOrBlank(src.Line(first))) ++first;
  if (first > src.LineCount()) src.Fail(0, "empty file; expected a header and one pose a line");
  const char sep = import_text::DetectSeparator(src.Line(first));
  const std::vector<std::string> head = import_text::SplitFields(src.Line(first), sep);
  bool header = false;
  for (const std::string& f : head) {
    double v;
    header = header || !import_text::ParseCsvNumber(f, sep, &v);
  }
  std::vector<int> columns;  // Column of each convention number.
  int id_column = -1, config_column = -1;
  std::string header_units;
  if (header) {
    std::map<std::string, int> index;
    std::map<std::string, std::string> units;
    for (size_t k = 0; k < head.size(); ++k) {
      const auto [name, unit] = import_text::CsvColumnName(head[k]);
      if (!index.emplace(name, static_cast<int>(k)).second) {
        src.Fail(first, "column '" + Excerpt(head[k]) + "' appears twice");
      }
      units[name] = unit;
    }
    std::vector<const CsvLayout*> matches;
    for (const CsvLayout& layout : CsvLayouts()) {
      bool all = true;
      for (const std::string& n : layout.names) all = all && index.count(n);
      if (all) matches.push_back(&layout);
    }
    if (matches.size() == 2 && matches[0]->names[0] == "actual_tcp_pose_0" &&
        matches[1]->names[0] == "target_tcp_pose_0") {
      matches.pop_back();  // An RTDE log with both: the measured pose.
      out->Warn(first, "using actual_TCP_pose (the measured pose), not target_TCP_pose");
    }
    if (matches.empty()) {
      src.Fail(first, "header '" + Excerpt(src.Line(first)) +
                          "' names no pose convention's columns; expected e.g. x,y,z,A,B,C "
                          "(kuka_xyzabc), x,y,z,W,P,R (fanuc_xyzwpr), x,y,z,qw,qx,qy,qz, "
                          "x,y,z,rx,ry,rz or m00..m33, and optionally id");
    }
    if (matches.size() > 1) {
      src.Fail(first, "header names the columns of both " +
                          PoseConventionName(matches[0]->convention) + " and " +
                          PoseConventionName(matches[1]->convention) + "; keep one set");
    }
    const CsvLayout& layout = *matches[0];
    PoseConvention convention = layout.convention;
    std::string angle_unit;
    for (size_t k = 3; k < layout.names.size() && convention != PoseConvention::kMatrix; ++k) {
      if (!units[layout.names[k]].empty()) angle_unit = units[layout.names[k]];
    }
    if (layout.rx_ry_rz) {
      if (options.convention == PoseConvention::kStaubliXyzrxryrz ||
          (!options.convention && angle_unit == "deg")) {
        convention = PoseConvention::kStaubliXyzrxryrz;
      } else if (!options.convention && angle_unit != "rad") {
        src.Fail(first,
                 "columns x,y,z,rx,ry,rz are Universal Robots' xyz_rotvec (radians) or "
                 "Staubli's staubli_xyzrxryrz (degrees); give the convention or write "
                 "the unit in the header, e.g. 'rx [rad]'");
      }
    }
    if (options.convention && *options.convention != convention) {
      src.Fail(first, "the header names " + PoseConventionName(convention) +
                          " columns but the convention asked for is " +
                          PoseConventionName(*options.convention));
    }
    const bool radians = convention == PoseConvention::kXyzRotvec;
    if (!angle_unit.empty() && convention != PoseConvention::kMatrix &&
        angle_unit != (radians ? "rad" : "deg")) {
      src.Fail(first, PoseConventionName(convention) + " angles are in " +
                          (radians ? "radians" : "degrees") + ", the header says '" +
                          Excerpt(angle_unit) + "'");
    }
    for (const std::string& n : layout.names) columns.push_back(index[n]);
    for (const char* n : {"x", "y", "z", "m03", "m13", "m23"}) {
      if (!index.count(n) || units[n].empty()) continue;
      if (units[n] != "mm" && units[n] != "m") {
        src.Fail(first,
                 "column " + std::string(n) + ": unit '" + Excerpt(units[n]) + "' is not mm or m");
      }
      if (!header_units.empty() && header_units != units[n]) {
        src.Fail(first, "the columns' units disagree (" + header_units + " and " + units[n] + ")");
      }
      header_units = units[n];
    }
    if (header_units.empty()) header_units = layout.units;
    for (const char* n : {"id", "name", "point", "pose", "label", "target"}) {
      if (id_column < 0 && index.count(n)) id_column = index[n];
    }
    for (const char* n : {"config", "cfg", "configuration"}) {
      if (config_column < 0 && index.count(n)) config_column = index[n];
    }
    std::string ignored;
    int ignored_count = 0;
    for (size_t k = 0; k < head.size(); ++k) {
      const int col = static_cast<int>(k);
      if (col == id_column || col == config_column ||
          std::find(columns.begin(), columns.end(), col) != columns.end()) {
        continue;
      }
      if (++ignored_count <= 6) ignored += (ignored.empty() ? "" : ", ") + Excerpt(head[k]);
    }
    if (ignored_count > 0) {
      out->Warn(
          first,
          "ignored columns: " + ignored +
              (ignored_count > 6 ? " and " + std::to_string(ignored_count - 6) + " more" : ""));
    }
    file->convention = convention;
  } else {
    if (!options.convention) {
      src.Fail(first,
               "no header naming the columns (e.g. id,x,y,z,A,B,C) and no convention "
               "given");
    }
    file->convention = *options.convention;
    const int count = PoseValueCount(file->convention);
    if (static_cast<int>(head.size()) != count) {
      src.Fail(first, "expected " + std::to_string(count) + " numbers for " +
                          PoseConventionName(file->convention) + " (no header), got " +
                          std::to_string(head.size()));
    }
    for (int k = 0; k < count; ++k) columns.push_back(k);
  }
  if (!options.units.empty() && !header_units.empty() && options.units != header_units) {
    src.Fail(first,
             "the header says " + header_units + ", the units asked for are " + options.units);
  }
  file->units = !options.units.empty() ? options.units : header_units;
  if (file->units.empty()) {
    file->units = file->convention == PoseConvention::kXyzRotvec ? "m" : "mm";
    file->units_assumed = true;
  }
  const std::vector<std::string> names = PoseValueNames(file->convention);
  int row = 0;
  for (int l = header ? first + 1 : first; l <= src.LineCount(); ++l) {
    if (import_text::IsCsvCommentOrBlank(src.Line(l))) continue;
    std::vector<std::string> fields = import_text::SplitFields(src.Line(l), sep);
    while (fields.size() > head.size() && fields.back().empty()) fields.pop_back();
    if (fields.size() != head.size()) {
      src.Fail(l, "expected " + std::to_string(head.size()) + " fields" +
                      (header ? " (as the header)" : "") + ", got " +
                      std::to_string(fields.size()));
    }
    ImportedPose pose;
    pose.line = l;
    ++row;
    for (size_t k = 0; k < columns.size(); ++k) {
      double v = 0.0;
      if (!import_text::ParseCsvNumber(fields[columns[k]], sep, &v)) {
        src.Fail(l, "column " + (header ? Excerpt(head[columns[k]]) : names[k]) +
                        ": expected a number, got '" + Excerpt(fields[columns[k]]) + "'");
      }
      pose.values.push_back(v);
    }
    if (id_column >= 0 && !fields[id_column].empty()) {
      pose.name = fields[id_column];
    } else {
      pose.name = "pose_" + std::to_string(row);
      pose.number = row;
    }
    if (config_column >= 0) pose.config = fields[config_column];
    out->Add(std::move(pose));
  }
}

// ------------------------------------------------------------------------------------ common

bool HasPoseLiteral(const std::string& text) {
  for (size_t p = text.find("p["); p != std::string::npos; p = text.find("p[", p + 1)) {
    if (p == 0 || !(std::isalnum(static_cast<unsigned char>(text[p - 1])) || text[p - 1] == '_')) {
      return true;
    }
  }
  return false;
}

Format DetectFormat(const SourceText& src) {
  const std::string ext = Lower(fs::path(src.name()).extension().string());
  if (ext == ".ls") return Format::kFanuc;
  if (ext == ".dat") return Format::kKuka;
  if (ext == ".src") return Format::kKukaProgram;
  if (ext == ".mod" || ext == ".modx" || ext == ".prg" || ext == ".sys") return Format::kRapid;
  if (ext == ".script" || ext == ".urscript") return Format::kUr;
  const std::string& text = src.text();
  if (ext == ".csv" || ext == ".txt" || ext == ".tsv") {
    return HasPoseLiteral(text) ? Format::kUr : Format::kCsv;
  }
  const std::string upper = Upper(text.substr(0, 1 << 20));
  if (upper.find("\n/POS") != std::string::npos && upper.find("/PROG") != std::string::npos) {
    return Format::kFanuc;
  }
  if (upper.find("ROBTARGET") != std::string::npos) return Format::kRapid;
  if (upper.find("DEFDAT") != std::string::npos || upper.find("E6POS") != std::string::npos) {
    return Format::kKuka;
  }
  if (HasPoseLiteral(text)) return Format::kUr;
  src.Fail(0, "unknown pose file format '" + Excerpt(ext) +
                  "': expected a FANUC .ls, KUKA .src/.dat, ABB .mod/.prg, Universal Robots "
                  ".script/.txt or a .csv table");
}

// Checks that apply to every format once the poses are read.
void FinishFile(const SourceText& src, PoseFile* file) {
  if (file->declared.empty()) src.Fail(0, "no poses found in this " + file->format);
  const std::vector<ImportedPose> poses = file->Ordered();
  if (poses.empty()) {
    src.Fail(0, "the motion instructions visit none of the " +
                    std::to_string(file->declared.size()) + " declared poses");
  }
  const ImportedPose* framed = nullptr;
  for (const ImportedPose& p : poses) {
    if (p.frame.empty()) continue;
    if (!framed) framed = &p;
    if (p.frame != framed->frame) {
      const std::string where =
          p.file.empty() ? src.Where(p.line) : p.file + ":" + std::to_string(p.line);
      throw InputError(where + ": " + p.name + " is in '" + p.frame + "' but " + framed->name +
                       " (line " + std::to_string(framed->line) + ") is in '" + framed->frame +
                       "'; all poses must share one user/base frame and one tool");
    }
  }
  const bool kuka = file->format.rfind("KUKA", 0) == 0;
  const std::string consequence =
      ": the result is that tool's pose of the sensor (zero the tool or re-record with the "
      "flange tool if you need flange_from_sensor)";
  if (framed) {
    const std::string& f = framed->frame;
    const std::string flange_tool = "TOOL_NO 0";
    const bool tool =
        (file->format.rfind("FANUC", 0) == 0 && f.find("UT 0") == std::string::npos) ||
        (file->format.rfind("ABB", 0) == 0 && f.rfind("tool0,", 0) != 0) ||
        (kuka && (f.size() < flange_tool.size() ||
                  f.compare(f.size() - flange_tool.size(), flange_tool.size(), flange_tool) != 0));
    if (tool) {
      file->warnings.push_back(src.name() + ": the poses are of the tool in '" + f +
                               "', not of the flange" + consequence);
    }
  } else if (kuka) {
    file->warnings.push_back(src.name() +
                             ": the poses are of the tool (TCP) they were taught with, which "
                             "the file does not name (no FDAT), not of the flange unless that "
                             "was TOOL_NO 0" +
                             consequence);
  }
  // Units that look wrong: no robot flange stays within 5 mm of the base origin (said of tables
  // only: a program's unit is the controller's, and its small values are placeholders or local
  // frames), and none reaches 50 m.
  double largest = 0.0;
  for (const ImportedPose& p : file->declared) {
    largest = std::max(largest, p.transform.translation().cwiseAbs().maxCoeff() /
                                    (file->units == "m" ? 1000.0 : 1.0));
  }
  const bool table = file->format == "CSV table";
  const bool doubtful =
      (table && file->units == "mm" && largest < 5.0) || (file->units == "m" && largest > 50.0);
  if (doubtful) {
    const std::string other = file->units == "mm" ? "m" : "mm";
    const std::string message = "translations are at most " + FormatDouble(largest) + " " +
                                file->units + ": they look like " +
                                (other == "m" ? "metres" : "millimetres");
    if (file->units_assumed)
      src.Fail(0, message + " (units " + file->units +
                      " were assumed); "
                      "give the units (" +
                      other + ")");
    file->warnings.push_back(src.name() + ": " + message);
  }
}

}  // namespace

std::vector<ImportedPose> PoseFile::Ordered() const {
  if (!motion_order) return declared;
  std::vector<ImportedPose> poses;
  for (size_t i : *motion_order) poses.push_back(declared[i]);
  return poses;
}

namespace {

// Refuses binary data, naming its line (and for a .tp the ASCII listing to print).
void CheckText(const std::string& text, const std::string& display_name) {
  const size_t nul = text.find('\0');
  if (nul == std::string::npos) return;
  const bool tp = Lower(fs::path(display_name).extension().string()) == ".tp";
  const size_t line_start = text.rfind('\n', nul);
  throw InputError(
      display_name + ":" +
      std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n')) +
      ": binary data (a NUL byte at column " +
      std::to_string(line_start == std::string::npos ? nul + 1 : nul - line_start) +
      "); expected a text file" +
      (tp ? " (a FANUC .tp program is binary: print it as an ASCII .ls listing)" : std::string()));
}

// The .dat beside a KUKA .src: same stem, extension .dat in any case; nullopt if none.
std::optional<fs::path> KukaDataBeside(const fs::path& program) {
  const fs::path dir = program.parent_path();
  std::vector<fs::path> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec), end; !ec && it != end;
       it.increment(ec)) {
    const fs::path name = it->path().filename();
    std::error_code status_ec;
    if (name.stem() == program.stem() && Lower(name.extension().string()) == ".dat" &&
        fs::is_regular_file(it->path(), status_ec)) {
      found.push_back(dir / name);
    }
  }
  std::sort(found.begin(), found.end());
  if (found.size() > 1) {
    throw InputError(program.string() + ": both " + found[0].string() + " and " +
                     found[1].string() + " are beside it; keep the program's one .dat");
  }
  if (found.empty()) return std::nullopt;
  return found[0];
}

}  // namespace

PoseFile ParsePoseText(const std::string& text, const std::string& display_name,
                       const PoseImportOptions& options,
                       const std::optional<CompanionText>& companion) {
  CheckText(text, display_name);
  if (!options.units.empty() && options.units != "mm" && options.units != "m") {
    throw InputError(display_name + ": units '" + Excerpt(options.units) + "': expected mm or m");
  }
  const SourceText src(display_name, text);
  PoseFile file;
  file.path = display_name;
  const Format format = DetectFormat(src);
  struct Fixed {
    Format format;
    const char* name;
    PoseConvention convention;
    const char* units;
  };
  static const Fixed fixed[] = {
      {Format::kFanuc, "FANUC TP listing", PoseConvention::kFanucXyzwpr, "mm"},
      {Format::kKuka, "KUKA data list", PoseConvention::kKukaXyzabc, "mm"},
      {Format::kKukaProgram, "KUKA program", PoseConvention::kKukaXyzabc, "mm"},
      {Format::kRapid, "ABB RAPID module", PoseConvention::kXyzQuatWxyz, "mm"},
      {Format::kUr, "Universal Robots script", PoseConvention::kXyzRotvec, "m"},
  };
  for (const Fixed& f : fixed) {
    if (f.format != format) continue;
    file.format = f.name;
    file.convention = f.convention;
    file.units = f.units;
    if (options.convention && *options.convention != f.convention) {
      src.Fail(0, std::string("a ") + f.name + " holds " + PoseConventionName(f.convention) +
                      " poses, not " + PoseConventionName(*options.convention));
    }
    if (!options.units.empty() && options.units != f.units) {
      src.Fail(0, std::string("a ") + f.name + "'s positions are in " + f.units + ", not " +
                      options.units);
    }
  }
  std::optional<SourceText> data;
  if (format == Format::kKukaProgram && companion) {
    CheckText(companion->text, companion->display_name);
    data.emplace(companion->display_name, companion->text);
  }
  PoseCollector collector(src, &file, format == Format::kUr || format == Format::kCsv);
  switch (format) {
    case Format::kFanuc:
      ParseFanuc(src, &collector);
      break;
    case Format::kKuka:
      ParseKuka(src, &collector);
      break;
    case Format::kKukaProgram:
      ParseKukaProgram(src, data ? &*data : nullptr, &collector);
      break;
    case Format::kRapid:
      ParseRapid(src, &collector);
      break;
    case Format::kUr:
      UrParser(src, &collector).Parse();
      break;
    case Format::kCsv:
      file.format = "CSV table";
      ParseCsv(src, options, &file, &collector);
      break;
  }
  FinishFile(src, &file);
  return file;
}

PoseFile ParsePoseFile(const fs::path& path, const PoseImportOptions& options) {
  const std::string text = ReadFileLimited(path, options.max_bytes, "--max-file-mib");
  std::optional<CompanionText> companion;
  if (Lower(path.extension().string()) == ".src") {
    if (const std::optional<fs::path> dat = KukaDataBeside(path)) {
      companion =
          CompanionText{ReadFileLimited(*dat, options.max_bytes, "--max-file-mib"), dat->string()};
    }
  }
  return ParsePoseText(text, path.string(), options, companion);
}

}  // namespace spherecal
