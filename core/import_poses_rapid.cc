// ABB RAPID modules (.mod, .modx, .prg, .sys): robtargets in the order of the instructions.
#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "core/import_poses_internal.h"

namespace spherecal::pose_import {
namespace {

std::string JoinNumbers(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t i = 0; i < v.size(); ++i) s += (i ? "," : "") + FormatDouble(v[i]);
  return s + "]";
}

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

}  // namespace

PoseFormat RapidFormat() {
  PoseFormat f;
  f.name = "ABB RAPID module";
  f.extensions = {".mod", ".modx", ".prg", ".sys"};
  f.sniff = [](const std::string& upper, const std::string&) {
    return upper.find("ROBTARGET") != std::string::npos;
  };
  f.convention = PoseConvention::kXyzQuatWxyz;
  f.units = "mm";
  f.flange_frame = [](const std::string& frame) { return frame.rfind("tool0,", 0) == 0; };
  f.parse = [](const ParseContext& c) { ParseRapid(c.src, c.out); };
  return f;
}

}  // namespace spherecal::pose_import
