// FANUC TP listings (.ls): /POS positions in the order of the /MN motion lines.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/import_poses_internal.h"

namespace spherecal::pose_import {
namespace {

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

}  // namespace

PoseFormat FanucFormat() {
  PoseFormat f;
  f.name = "FANUC TP listing";
  f.extensions = {".ls"};
  f.sniff = [](const std::string& upper, const std::string&) {
    return upper.find("\n/POS") != std::string::npos && upper.find("/PROG") != std::string::npos;
  };
  f.convention = PoseConvention::kFanucXyzwpr;
  f.units = "mm";
  f.flange_frame = [](const std::string& frame) { return frame.find("UT 0") != std::string::npos; };
  f.parse = [](const ParseContext& c) { ParseFanuc(c.src, c.out); };
  return f;
}

}  // namespace spherecal::pose_import
