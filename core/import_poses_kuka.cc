// KUKA data lists (.dat) and programs (.src, with the .dat beside them).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/import_poses_internal.h"

namespace spherecal::pose_import {
namespace fs = std::filesystem;

namespace {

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

}  // namespace

namespace {

// The poses of a KUKA file are of the tool they were taught with: flange only if TOOL_NO 0.
bool KukaFlangeFrame(const std::string& frame) {
  const std::string flange_tool = "TOOL_NO 0";
  return frame.size() >= flange_tool.size() &&
         frame.compare(frame.size() - flange_tool.size(), flange_tool.size(), flange_tool) == 0;
}

constexpr const char* kKukaUnnamedTool =
    "the poses are of the tool (TCP) they were taught with, which the file does not name (no "
    "FDAT), not of the flange unless that was TOOL_NO 0";

}  // namespace

PoseFormat KukaDataFormat() {
  PoseFormat f;
  f.name = "KUKA data list";
  f.extensions = {".dat"};
  f.sniff = [](const std::string& upper, const std::string&) {
    return upper.find("DEFDAT") != std::string::npos || upper.find("E6POS") != std::string::npos;
  };
  f.convention = PoseConvention::kKukaXyzabc;
  f.units = "mm";
  f.flange_frame = KukaFlangeFrame;
  f.unnamed_tool = kKukaUnnamedTool;
  f.parse = [](const ParseContext& c) { ParseKuka(c.src, c.out); };
  return f;
}

PoseFormat KukaProgramFormat() {
  PoseFormat f;
  f.name = "KUKA program";
  f.extensions = {".src"};
  f.convention = PoseConvention::kKukaXyzabc;
  f.units = "mm";
  f.companion_extension = ".dat";
  f.flange_frame = KukaFlangeFrame;
  f.unnamed_tool = kKukaUnnamedTool;
  f.parse = [](const ParseContext& c) { ParseKukaProgram(c.src, c.companion, c.out); };
  return f;
}

}  // namespace spherecal::pose_import
