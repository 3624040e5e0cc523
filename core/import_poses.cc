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
  std::string name;         // Declared name; empty for an inline pose.
  size_t inline_index = 0;  // Index into declared for an inline pose.
  int line = 0;
  std::string frame;  // The frames the instruction names, if any.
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
    const double length_to_mm = file_->units == "m" ? 1000.0 : 1.0;
    if (!CheckPoseRange(pose.convention, pose.values, length_to_mm, &error) ||
        !PoseFromValues(pose.convention, pose.values, length_to_mm, &pose.transform, &error)) {
      source_.Fail(pose.line, pose.name + ": " + error);
    }
    index_[key] = file_->declared.size();
    file_->declared.push_back(std::move(pose));
    return file_->declared.size() - 1;
  }

  std::vector<ImportedPose>& declared() { return file_->declared; }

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
        Warn(v.line, pose.name + " is moved to again (first at line " + std::to_string(it->second) +
                         "); it is listed once");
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

// ------------------------------------------------------------------------------------- FANUC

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
          const std::string value(c.Next().text);
          if (keep && Lower(key) == "config") config = value;
          if (keep && Lower(key) == "uf") uf = value;
          if (keep && Lower(key) == "ut") ut = value;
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
      if (n != std::floor(n) || std::abs(n) > 1e9) {  // Not a position number (no int cast).
        src.Fail(s.line,
                 "P[" + Excerpt(tokens[i + 2].text) + "]: expected a whole position number");
      }
      out->AddVisit({"P[" + std::to_string(static_cast<int>(n)) + "]", 0, s.line, ""});
    }
  }
}

void ParseFanuc(const SourceText& src, PoseCollector* out) {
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
  ParseFanucPositions(src, offset(pos_begin), offset(pos_end), out);
  if (find("MN", &mn_begin, &mn_end)) ParseFanucProgram(src, mn_begin, mn_end, out);
  out->Finish(/*undeclared_fails=*/true);
}

// -------------------------------------------------------------------------------------- KUKA

std::string Upper(std::string_view text) {
  std::string s(text);
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  return s;
}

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

void ParseKuka(const SourceText& src, PoseCollector* out) {
  LexRules rules;
  rules.line_comments = {";"};
  rules.single_quotes = true;
  const std::set<std::string> cartesian = {"E6POS", "POS", "FRAME", "E3POS"};
  const std::set<std::string> joint = {"E6AXIS", "AXIS", "E3AXIS"};
  std::map<std::string, std::string> arrays;  // Lower-case array name -> type.
  std::map<std::string, std::string> frames;  // Lower-case FDAT name -> "BASE_NO b, TOOL_NO t".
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
      if (it == arrays.end()) continue;
      type = it->second;
      name = std::string(c.Next().text);
      element = true;
    } else {
      continue;
    }
    if (!cartesian.count(type) && !joint.count(type) && type != "FDAT") continue;
    if (c.Peek().Is("[")) {
      if (!element) {  // DECL E6POS XPTS[10]: its elements follow as XPTS[1]={...}.
        arrays[Lower(name)] = type;
        continue;
      }
      c.Next();
      name += "[" + std::to_string(c.ExpectInt(name + " index")) + "]";
      c.Expect("]", name);
    }
    if (!c.Accept("=")) continue;  // Declared without a value.
    const std::map<std::string, KrlField> fields = ParseKrlAggregate(&c, name);
    if (joint.count(type)) {
      out->Warn(l, name + " is an " + type + " (joint angles), not a Cartesian pose; skipped");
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
    const KrlField* s = get("S");
    const KrlField* t = get("T");
    if (s) pose.config = "S " + s->text;
    if (t) pose.config += (s ? ", T " : "T ") + t->text;
    out->Add(std::move(pose));
  }
  out->Finish(false);
  // The inline forms' FDAT "FP1" holds the tool and base of "XP1".
  for (ImportedPose& pose : out->declared()) {
    if (pose.name.size() < 2 || (pose.name[0] != 'X' && pose.name[0] != 'x')) continue;
    auto it = frames.find("f" + Lower(pose.name.substr(1)));
    if (it != frames.end()) pose.frame = it->second;
  }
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

// "robtarget NAME[{n}] := VALUE" starting at tokens[i] == robtarget; returns the next index.
size_t ParseRobtargetDeclaration(const SourceText& src, const std::vector<Token>& tokens, size_t i,
                                 PoseCollector* out) {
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
    out->Add(RobtargetPose(src, value, name));
  } else if (dims.size() == 1) {
    if (static_cast<int>(value.lists.size()) != dims[0]) {
      src.Fail(line, name + ": declared with " + std::to_string(dims[0]) + " elements, given " +
                         std::to_string(value.lists.size()));
    }
    for (size_t k = 0; k < value.lists.size(); ++k) {
      out->Add(RobtargetPose(src, value.lists[k], name + "{" + std::to_string(k + 1) + "}"));
    }
  } else {
    out->Warn(line, name + ": multi-dimensional robtarget arrays are not supported; skipped");
  }
  return c.position();
}

std::string TokensText(const std::vector<Token>& tokens, Range r) {
  std::string s;
  for (size_t i = r.begin; i < r.end; ++i) s += tokens[i].text;
  return s;
}

// MoveL/MoveJ/MoveC... at tokens[i]; returns the index after its ';'.
size_t ParseRapidMotion(const SourceText& src, const std::vector<Token>& tokens, size_t i,
                        PoseCollector* out) {
  const std::string instruction = Lower(tokens[i].text);
  const bool trigg = instruction.rfind("trigg", 0) == 0;
  const bool circular = instruction[trigg ? 5 : 4] == 'c';
  const int line = src.LineAt(tokens[i].offset);
  size_t end = i + 1;
  while (end + 1 < tokens.size() && !tokens[end].Is(";")) ++end;
  std::vector<Range> positional;
  for (const Range& a : SplitArguments(tokens, {i + 1, end})) {
    if (!a.empty() && !tokens[a.begin].Is("\\")) positional.push_back(a);  // Not \Conc.
  }
  out->SawMotion();
  std::string frame;
  const size_t tool_arg = circular ? 4 : 3;
  if (!trigg && positional.size() > tool_arg &&
      tokens[positional[tool_arg].begin].kind == TokenKind::kIdent) {
    std::string wobj = "wobj0";
    for (size_t k = i; k + 4 < end; ++k) {
      if (tokens[k].Is("\\") && tokens[k + 1].Is("WObj") && tokens[k + 2].Is(":") &&
          tokens[k + 3].Is("=")) {
        wobj = std::string(tokens[k + 4].text);
      }
    }
    frame = std::string(tokens[positional[tool_arg].begin].text) + ", " + wobj;
  }
  for (size_t k = 0; k < (circular ? 2u : 1u) && k < positional.size(); ++k) {
    Range target = positional[k];
    for (size_t j = target.begin; j < target.end; ++j) {
      if (tokens[j].Is("\\")) target.end = j;  // p10\ID:=5
    }
    const size_t n = target.end - target.begin;
    const Token& first = tokens[target.begin];
    if (n == 1 && first.kind == TokenKind::kIdent) {
      out->AddVisit({std::string(first.text), 0, line, frame});
    } else if (n == 4 && first.kind == TokenKind::kIdent && tokens[target.begin + 1].Is("{") &&
               tokens[target.begin + 2].kind == TokenKind::kNumber &&
               tokens[target.begin + 3].Is("}")) {
      out->AddVisit(
          {std::string(first.text) + "{" + std::string(tokens[target.begin + 2].text) + "}", 0,
           line, frame});
    } else if (n > 0 && first.Is("[")) {
      TokenCursor c(src, tokens, target.begin);
      const ValueList v = ParseValueList(&c, "inline target");
      const size_t index = out->Add(RobtargetPose(src, v, "*line" + std::to_string(line)));
      out->AddVisit({"", index, line, frame});
    } else {
      out->Warn(line, std::string(tokens[i].text) + std::string(" moves to an expression '") +
                          Excerpt(TokensText(tokens, target)) +
                          "', not to a declared robtarget; skipped");
    }
  }
  return end + 1;
}

// The RAPID instructions whose first argument (MoveC*: first two) is a robtarget.
bool IsRapidMotion(const Token& t) {
  static const std::set<std::string> instructions = {
      "movel",     "movej",     "movec",     "moveldo", "movejdo", "movecdo",
      "movelsync", "movejsync", "movecsync", "movelao", "movejao", "movecao",
      "movelgo",   "movejgo",   "movecgo",   "triggl",  "triggj",  "triggc"};
  return t.kind == TokenKind::kIdent && instructions.count(Lower(t.text)) > 0;
}

void ParseRapid(const SourceText& src, PoseCollector* out) {
  LexRules rules;
  rules.line_comments = {"!"};
  const std::vector<Token> tokens = import_text::Tokenize(src, 0, src.text().size(), rules);
  for (size_t i = 0; i + 1 < tokens.size();) {
    if (tokens[i].Is("robtarget") && tokens[i + 1].kind == TokenKind::kIdent) {
      i = ParseRobtargetDeclaration(src, tokens, i, out);
    } else if (IsRapidMotion(tokens[i]) && !tokens[i + 1].Is("(")) {
      i = ParseRapidMotion(src, tokens, i, out);
    } else {
      ++i;
    }
  }
  out->Finish(false);
}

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
    std::vector<std::string> calls;  // Enclosing calls (their names) at the current token.
    for (size_t i = 0; i + 1 < tokens_.size();) {
      const Token& t = tokens_[i];
      if (IsPoseLiteral(tokens_, i)) {
        const Token* prev = i > 0 ? &tokens_[i - 1] : nullptr;
        const int line = src_.LineAt(t.offset);
        if (prev && prev->Is("=") && i >= 2 && tokens_[i - 2].kind == TokenKind::kIdent) {
          i = AddLiteral(i, std::string(tokens_[i - 2].text));
        } else if (!prev || src_.LineAt(prev->offset) < line) {
          i = AddLiteral(i, "");
        } else {
          out_->Warn(line, "p[...] " +
                               (calls.empty() ? std::string("in an expression")
                                              : "inside " + calls.back() + "(...)") +
                               " is not a robot pose; ignored");
          i = MatchingClose(tokens_, i + 1, tokens_.size()) + 1;
        }
        continue;
      }
      if (t.kind == TokenKind::kIdent && tokens_[i + 1].Is("(") && IsMove(t)) {
        i = ParseMove(i);
        continue;
      }
      if (t.Is("(")) calls.push_back(i > 0 ? std::string(tokens_[i - 1].text) : "");
      if (t.Is(")") && !calls.empty()) calls.pop_back();
      ++i;
    }
    out_->Finish(false);
  }

 private:
  static bool IsMove(const Token& t) {
    return t.Is("movej") || t.Is("movel") || t.Is("movep") || t.Is("movec");
  }

  // Adds the literal p[...] at tokens_[i]; returns the index after its ']'.
  size_t AddLiteral(size_t i, const std::string& name, size_t* index = nullptr) {
    TokenCursor c(src_, tokens_, i + 1);
    ImportedPose pose;
    pose.line = c.Line();
    pose.name = name.empty() ? "pose_" + std::to_string(++unnamed_) : name;
    const ValueList v = ParseValueList(&c, pose.name);
    if (v.numbers.size() != 6) {
      src_.Fail(pose.line, pose.name + ": expected p[x, y, z, rx, ry, rz] (6 numbers), got " +
                               std::to_string(v.lists.empty() ? v.numbers.size() : 0) + " numbers");
    }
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
      out_->AddVisit({std::string(first.text), 0, line, ""});
    } else if (IsPoseLiteral(tokens_, r.begin)) {
      size_t index = 0;
      AddLiteral(r.begin, "", &index);
      out_->AddVisit({"", index, line, ""});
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
                  "': expected a FANUC .ls, KUKA .dat, ABB .mod/.prg, Universal Robots "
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
      src.Fail(p.line, p.name + " is in '" + p.frame + "' but " + framed->name + " (line " +
                           std::to_string(framed->line) + ") is in '" + framed->frame +
                           "'; all poses must share one user/base frame and one tool");
    }
  }
  if (framed) {
    const std::string& f = framed->frame;
    const bool tool =
        (file->format.rfind("FANUC", 0) == 0 && f.find("UT 0") == std::string::npos) ||
        (file->format.rfind("ABB", 0) == 0 && f.rfind("tool0,", 0) != 0);
    if (tool) {
      file->warnings.push_back(src.name() + ": the poses are of the tool in '" + f +
                               "', not of the flange: the result is that tool's pose of the "
                               "sensor (zero the tool or re-record with the flange tool if you "
                               "need flange_from_sensor)");
    }
  }
  // Units that look wrong: no robot flange stays within 5 mm of the base origin, and none
  // reaches 50 m.
  double largest = 0.0;
  for (const ImportedPose& p : file->declared) {
    largest = std::max(largest, p.transform.translation().cwiseAbs().maxCoeff() /
                                    (file->units == "m" ? 1000.0 : 1.0));
  }
  const bool doubtful =
      (file->units == "mm" && largest < 5.0) || (file->units == "m" && largest > 50.0);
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

PoseFile ParsePoseText(const std::string& text, const std::string& display_name,
                       const PoseImportOptions& options) {
  if (const size_t nul = text.find('\0'); nul != std::string::npos) {
    const bool tp = Lower(fs::path(display_name).extension().string()) == ".tp";
    const size_t line_start = text.rfind('\n', nul);
    throw InputError(
        display_name + ":" +
        std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n')) +
        ": binary data (a NUL byte at column " +
        std::to_string(line_start == std::string::npos ? nul + 1 : nul - line_start) +
        "); expected a text file" +
        (tp ? " (a FANUC .tp program is binary: print it as an ASCII .ls listing)"
            : std::string()));
  }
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
  PoseCollector collector(src, &file, format == Format::kUr || format == Format::kCsv);
  switch (format) {
    case Format::kFanuc:
      ParseFanuc(src, &collector);
      break;
    case Format::kKuka:
      ParseKuka(src, &collector);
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
  return ParsePoseText(ReadFileLimited(path, options.max_bytes, "--max-file-mib"), path.string(),
                       options);
}

}  // namespace spherecal
