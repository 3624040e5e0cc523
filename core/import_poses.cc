// Pose file parsers: FANUC .ls, KUKA .dat, ABB RAPID, Universal Robots script, CSV.
#include <algorithm>
#include <cmath>
#include <map>
#include <set>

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

enum class Format { kFanuc, kKuka, kRapid, kUr, kCsv };

// A token range [begin, end) of a statement or an argument.
struct Range {
  size_t begin = 0;
  size_t end = 0;
  bool empty() const { return begin >= end; }
};

// A motion instruction's reference to a pose, resolved once every declaration is known.
struct Visit {
  std::string name;          // Declared name; empty for an inline pose.
  size_t inline_index = 0;   // Index into declared for an inline pose.
  int line = 0;
  std::string frame;         // The frames the instruction names, if any.
};

// Collects the poses of one file: checks names, converts values, keeps the motion order.
class PoseCollector {
 public:
  PoseCollector(const SourceText& source, PoseFile* file, bool case_sensitive)
      : source_(source), file_(file), case_sensitive_(case_sensitive) {}

  // Adds a declared pose (values in file->convention and file->units); returns its index.
  size_t Add(ImportedPose pose) {
    const std::string key = Key(pose.name);
    if (auto it = index_.find(key); it != index_.end()) {
      source_.Fail(pose.line, pose.name + " is declared twice (first at line " +
                                  std::to_string(file_->declared[it->second].line) + ")");
    }
    pose.convention = file_->convention;
    pose.units = file_->units;
    if (!pose.number) pose.number = LastNumber(pose.name);
    std::string error;
    if (!PoseFromValues(pose.convention, pose.values, file_->units == "m" ? 1000.0 : 1.0,
                        &pose.transform, &error)) {
      source_.Fail(pose.line, pose.name + ": " + error);
    }
    index_[key] = file_->declared.size();
    file_->declared.push_back(std::move(pose));
    return file_->declared.size() - 1;
  }

  bool Has(const std::string& name) const { return index_.count(Key(name)) > 0; }

  void AddVisit(Visit visit) { visits_.push_back(std::move(visit)); }
  void SawMotion() { saw_motion_ = true; }

  // Resolves the visits into file->motion_order (first visit of each pose). `undeclared_fails`:
  // a visit of an undeclared name is an error (FANUC) rather than a skipped warning.
  void Finish(bool undeclared_fails) {
    if (!saw_motion_ && visits_.empty()) return;
    std::vector<size_t> order;
    std::map<size_t, int> first_line;
    for (const Visit& v : visits_) {
      size_t index = v.inline_index;
      if (!v.name.empty()) {
        auto it = index_.find(Key(v.name));
        if (it == index_.end()) {
          const std::string message = v.name + " is moved to but not declared in this file";
          if (undeclared_fails) source_.Fail(v.line, message);
          Warn(v.line, message + "; skipped");
          continue;
        }
        index = it->second;
      }
      ImportedPose& pose = file_->declared[index];
      if (auto it = first_line.find(index); it != first_line.end()) {
        Warn(v.line, pose.name + " is moved to again (first at line " +
                         std::to_string(it->second) + "); it is listed once");
        continue;
      }
      first_line[index] = v.line;
      if (pose.frame.empty()) pose.frame = v.frame;
      order.push_back(index);
    }
    file_->motion_order = order;
  }

  void Warn(int line, const std::string& message) {
    file_->warnings.push_back(source_.Where(line) + ": " + message);
  }

 private:
  std::string Key(const std::string& name) const { return case_sensitive_ ? name : Lower(name); }

  const SourceText& source_;
  PoseFile* file_;
  bool case_sensitive_;
  std::map<std::string, size_t> index_;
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

// Index of the bracket closing the one at `open` (same kind), or `end` if unbalanced.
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
  std::vector<double> numbers;  // When this is a list of numbers.
  std::vector<ValueList> lists;  // When this is a list of lists.
  int line = 0;
};

ValueList ParseValueList(TokenCursor* c, const std::string& what) {
  ValueList list;
  list.line = c->Line();
  c->Expect("[", what);
  if (c->Accept("]")) return list;
  do {
    if (c->Peek().Is("[")) {
      if (!list.numbers.empty()) c->Fail(what + ": a list mixes numbers and lists");
      list.lists.push_back(ParseValueList(c, what));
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

// ------------------------------------------------------------------------------------- FANUC

bool StartsWithWord(std::string_view text, std::string_view word) {
  return text.size() >= word.size() && text.substr(0, word.size()) == word &&
         (text.size() == word.size() || !std::isalnum(static_cast<unsigned char>(text[word.size()])));
}

void ParseFanucPositions(const SourceText& src, size_t begin, size_t end, PoseCollector* out) {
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
          const Token& value = c.Next();
          if (!keep) continue;
          if (Lower(key) == "config") config = std::string(value.text);
          if (Lower(key) == "uf") uf = std::string(value.text);
          if (Lower(key) == "ut") ut = std::string(value.text);
        } else {
          c.Expect("=", what);
          const int value_line = c.Line();
          const double value = c.ExpectNumber(what);
          const std::string unit = c.Peek().kind == TokenKind::kIdent ? c.ExpectIdent(what) : "";
          if (keep) {
            const std::string k = Lower(key);
            if (k.size() >= 2 && k[0] == 'j' && std::isdigit(static_cast<unsigned char>(k[1]))) {
              src.Fail(value_line, name + " is in joint representation (" + key +
                                       "); change it to Cartesian on the pendant "
                                       "(POSITION > [REPRE] > Cartesian) and print it again");
            }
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
    out->Add(std::move(pose));
  }
}

void ParseFanucProgram(const SourceText& src, size_t begin_line, size_t end_line,
                       PoseCollector* out) {
  // Statements: "  12:L P[3] 100mm/sec FINE ;", continued on lines that start with ':'.
  struct Statement {
    int line;
    size_t begin, end;
  };
  std::vector<Statement> statements;
  for (size_t l = begin_line; l < end_line; ++l) {
    const int line = static_cast<int>(l);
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
    const std::string_view text = Trim(std::string_view(src.text()).substr(s.begin, s.end - s.begin));
    if (text.empty() || text[0] == '!' || text.substr(0, 2) == "//") continue;  // Comments.
    if (text.size() < 2 || std::string_view("JLCA").find(text[0]) == std::string_view::npos ||
        !std::isspace(static_cast<unsigned char>(text[1]))) {
      continue;
    }
    out->SawMotion();
    const std::vector<Token> tokens = import_text::Tokenize(src, s.begin, s.end, rules);
    for (size_t i = 0; i + 2 < tokens.size(); ++i) {
      const Token& t = tokens[i];
      if (t.Is("offset") || t.Is("tool_offset") || t.Is("voffset")) {
        out->Warn(s.line, "this motion has an offset (" + std::string(t.text) +
                              "): the robot was not at the recorded position");
      }
      if (!(t.kind == TokenKind::kIdent && t.text == "P" && tokens[i + 1].Is("["))) continue;
      double n = 0;
      if (tokens[i + 2].kind != TokenKind::kNumber ||
          !import_text::ParseDecimal(tokens[i + 2].text, &n)) {
        out->Warn(s.line, "indirect position P[" + std::string(tokens[i + 2].text) +
                              "...] cannot be followed; skipped");
        continue;
      }
      out->AddVisit({"P[" + std::to_string(static_cast<int>(n)) + "]", 0, s.line, ""});
    }
  }
}

void ParseFanuc(const SourceText& src, PoseCollector* out) {
  int mn = 0, pos = 0, mn_end = src.LineCount() + 1, pos_end = src.LineCount() + 1;
  bool prog = false;
  for (int l = 1; l <= src.LineCount(); ++l) {
    const std::string_view t = Trim(src.Line(l));
    if (t.size() < 2 || t[0] != '/' || !std::isalpha(static_cast<unsigned char>(t[1]))) continue;
    const std::string_view word = t.substr(1);
    if (mn && mn_end > src.LineCount()) mn_end = (pos == 0 || l > mn) ? l : mn_end;
    if (pos && pos_end > src.LineCount() && l > pos) pos_end = l;
    if (StartsWithWord(word, "PROG")) prog = true;
    if (StartsWithWord(word, "MN")) mn = l, mn_end = src.LineCount() + 1;
    if (StartsWithWord(word, "POS")) pos = l, pos_end = src.LineCount() + 1;
  }
  if (!pos) {
    src.Fail(0, prog ? "no /POS section: the program has no positions"
                     : "not a FANUC TP listing: expected /PROG, /MN and /POS sections");
  }
  const size_t end = pos_end <= src.LineCount() ? src.LineStart(pos_end) : src.text().size();
  const size_t begin = pos + 1 <= src.LineCount() ? src.LineStart(pos + 1) : end;
  ParseFanucPositions(src, begin, end, out);
  if (mn) ParseFanucProgram(src, mn + 1, std::min(mn_end, src.LineCount() + 1), out);
  out->Finish(/*undeclared_fails=*/true);
}

// -------------------------------------------------------------------------------------- KUKA

struct KrlField {
  double number = 0.0;
  bool is_number = false;
  std::string text;  // As written.
  int line = 0;
};

// {X 1.0,Y 2.0,S 6,IPO_FRAME #BASE,POINT2[] " "}: field name -> value (upper-case names).
std::map<std::string, KrlField> ParseKrlAggregate(TokenCursor* c, const std::string& what) {
  std::map<std::string, KrlField> fields;
  c->Expect("{", what);
  if (c->Accept("}")) return fields;
  do {
    const std::string key = c->ExpectIdent(what + " field");
    std::string upper = key;
    std::transform(upper.begin(), upper.end(), upper.begin(),
                   [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
    if (c->Accept("[")) c->Expect("]", what + " " + key);
    KrlField f;
    f.line = c->Line();
    if (c->Peek().Is("{")) {
      const size_t close = MatchingClose(*new std::vector<Token>(), 0, 0);  // Placeholder.
      (void)close;
    }
    if (c->Peek().Is("{")) {
      int depth = 0;
      do {
        if (c->Peek().Is("{")) ++depth;
        if (c->Peek().Is("}")) --depth;
        if (c->AtEnd()) c->Fail(what + ": unbalanced braces");
        c->Next();
      } while (depth > 0);
    } else if (c->Accept("#")) {
      f.text = "#" + c->ExpectIdent(what + " " + key);
    } else if (c->Peek().kind == TokenKind::kString) {
      f.text = "'" + std::string(c->Next().text) + "'";
    } else if (c->Peek().kind == TokenKind::kIdent) {
      f.text = c->ExpectIdent(what + " " + key);  // TRUE, FALSE.
    } else {
      const Token& first = c->Peek();
      f.number = c->ExpectNumber(what + " " + key);
      f.is_number = true;
      f.text = std::string(src_text_between(first, c->Peek()));
    }
    if (!fields.emplace(upper, f).second) c->Fail(what + ": " + key + " is given twice");
  } while (c->Accept(","));
  c->Expect("}", what);
  return fields;
}

}  // namespace
}  // namespace spherecal
