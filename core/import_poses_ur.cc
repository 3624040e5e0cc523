// Universal Robots scripts (.script, .urscript; a .txt with p[...]): p[...] literals, in the
// order of the movej/movel/movep/movec calls.
#include <cctype>
#include <optional>
#include <string>
#include <vector>

#include "core/import_poses_internal.h"

namespace spherecal::pose_import {
namespace {

bool HasPoseLiteral(const std::string& text) {
  for (size_t p = text.find("p["); p != std::string::npos; p = text.find("p[", p + 1)) {
    if (p == 0 || !(std::isalnum(static_cast<unsigned char>(text[p - 1])) || text[p - 1] == '_')) {
      return true;
    }
  }
  return false;
}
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

}  // namespace

PoseFormat UrFormat() {
  PoseFormat f;
  f.name = "Universal Robots script";
  f.extensions = {".script", ".urscript"};
  f.claimed_extensions = {".csv", ".txt", ".tsv"};
  f.sniff = [](const std::string&, const std::string& text) { return HasPoseLiteral(text); };
  f.convention = PoseConvention::kXyzRotvec;
  f.units = "m";
  f.case_sensitive_names = true;
  f.parse = [](const ParseContext& c) { UrParser(c.src, c.out).Parse(); };
  return f;
}

}  // namespace spherecal::pose_import
