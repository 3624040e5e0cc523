#include "core/import_text.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "core/error.h"
#include "core/session_io.h"

namespace spherecal {
namespace import_text {
namespace {

bool IsIdentStart(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool IsIdentChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

std::string Describe(const Token& t) {
  if (t.kind == TokenKind::kEnd) return "the end of the statement";
  return "'" + Excerpt(t.text) + "'";
}

}  // namespace

// Refuses text that is not UTF-8 (CheckUtf8Text) before anything is parsed.
SourceText::SourceText(std::string name, std::string text) : name_(std::move(name)) {
  CheckUtf8Text(text, name_);
  size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  text_.reserve(text.size());
  for (; i < text.size(); ++i) {
    if (text[i] == '\r') {
      if (i + 1 < text.size() && text[i + 1] == '\n') continue;
      text_ += '\n';
    } else {
      text_ += text[i];
    }
  }
  line_starts_.push_back(0);
  for (size_t k = 0; k < text_.size(); ++k) {
    if (text_[k] == '\n' && k + 1 < text_.size()) line_starts_.push_back(k + 1);
  }
}

int SourceText::LineAt(size_t offset) const {
  auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
  return static_cast<int>(it - line_starts_.begin());
}

size_t SourceText::LineStart(int line) const { return line_starts_.at(line - 1); }

size_t SourceText::LineEnd(int line) const {
  const size_t end = text_.find('\n', LineStart(line));
  return end == std::string::npos ? text_.size() : end;
}

std::string_view SourceText::Line(int line) const {
  return std::string_view(text_).substr(LineStart(line), LineEnd(line) - LineStart(line));
}

std::string SourceText::Where(int line) const {
  return line > 0 ? name_ + ":" + std::to_string(line) : name_;
}

void SourceText::Fail(int line, const std::string& message) const {
  throw InputError(Where(line) + ": " + message);
}

bool Token::Is(std::string_view s) const {
  if (kind == TokenKind::kIdent) return Lower(text) == Lower(s);
  return kind != TokenKind::kEnd && text == s;
}

std::vector<Token> Tokenize(const SourceText& source, size_t begin, size_t end,
                            const LexRules& rules) {
  const std::string& s = source.text();
  end = std::min(end, s.size());
  std::vector<Token> tokens;
  size_t i = begin;
  auto make = [&](TokenKind kind, size_t from, size_t to, size_t at) {
    tokens.push_back(Token{kind, std::string_view(s).substr(from, to - from), at});
  };
  // A token takes 32 bytes: a cap keeps a hostile 64 MiB file of commas below 400 MB.
  constexpr size_t kMaxTokens = 12000000;
  while (i < end) {
    const char c = s[i];
    if (tokens.size() >= kMaxTokens) {
      source.Fail(source.LineAt(i), "more than " + std::to_string(kMaxTokens) +
                                        " tokens; split the program or export the poses as CSV");
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    bool comment = false;
    for (const std::string& marker : rules.line_comments) {
      if (s.compare(i, marker.size(), marker) == 0) comment = true;
    }
    if (comment) {
      while (i < end && s[i] != '\n') ++i;
      continue;
    }
    const size_t start = i;
    if (IsIdentStart(c)) {
      while (i < end && IsIdentChar(s[i])) ++i;
      make(TokenKind::kIdent, start, i, start);
    } else if (IsDigit(c) || (c == '.' && i + 1 < end && IsDigit(s[i + 1]))) {
      while (i < end) {
        if (IsIdentChar(s[i]) || s[i] == '.') {
          ++i;
        } else if ((s[i] == '+' || s[i] == '-') && (s[i - 1] == 'e' || s[i - 1] == 'E')) {
          ++i;
        } else {
          break;
        }
      }
      make(TokenKind::kNumber, start, i, start);
    } else if ((c == '"' && rules.double_quotes) || (c == '\'' && rules.single_quotes)) {
      ++i;
      while (i < end && s[i] != c && s[i] != '\n') ++i;
      if (i >= end || s[i] != c) {
        source.Fail(source.LineAt(start),
                    "unterminated string " + Excerpt(s.substr(start, i - start)));
      }
      make(TokenKind::kString, start + 1, i, start);
      ++i;
    } else {
      ++i;
      make(TokenKind::kPunct, start, i, start);
    }
  }
  tokens.push_back(Token{TokenKind::kEnd, std::string_view(), end});
  return tokens;
}

TokenCursor::TokenCursor(const SourceText& source, const std::vector<Token>& tokens, size_t begin)
    : source_(source), tokens_(tokens), pos_(begin) {}

const Token& TokenCursor::Peek(size_t ahead) const {
  return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)];
}

const Token& TokenCursor::Next() {
  const Token& t = Peek();
  if (pos_ + 1 < tokens_.size()) ++pos_;
  return t;
}

int TokenCursor::Line() const { return source_.LineAt(Peek().offset); }

bool TokenCursor::Accept(std::string_view text) {
  if (!Peek().Is(text)) return false;
  Next();
  return true;
}

void TokenCursor::Expect(std::string_view text, const std::string& what) {
  if (!Accept(text)) {
    Fail(what + ": expected '" + std::string(text) + "', got " + Describe(Peek()));
  }
}

double TokenCursor::ExpectNumber(const std::string& what) {
  std::string text;
  const size_t start = pos_;
  if (Peek().Is("-") || Peek().Is("+")) text = std::string(Next().text);
  double value = 0.0;
  if (Peek().kind != TokenKind::kNumber || !ParseDecimal(text + std::string(Peek().text), &value)) {
    pos_ = start + (text.empty() ? 0 : 1);
    Fail(what + ": expected a number, got " + (text.empty() ? "" : "'" + text + "' then ") +
         Describe(Peek()));
  }
  Next();
  return value;
}

int TokenCursor::ExpectInt(const std::string& what) {
  const size_t start = pos_;
  const double value = ExpectNumber(what);
  if (value != std::floor(value) || std::abs(value) > 1e9) {
    pos_ = start;
    Fail(what + ": expected a whole number, got " + Describe(Peek()));
  }
  return static_cast<int>(value);
}

std::string TokenCursor::ExpectIdent(const std::string& what) {
  if (Peek().kind != TokenKind::kIdent) Fail(what + ": expected a name, got " + Describe(Peek()));
  return std::string(Next().text);
}

void TokenCursor::Fail(const std::string& message) const { source_.Fail(Line(), message); }

bool ParseDecimal(std::string_view text, double* value) {
  text = Trim(text);
  if (text.empty()) return false;
  size_t i = (text[0] == '+' || text[0] == '-') ? 1 : 0;
  // Only a plain decimal: digits, one '.', digits, then an optional exponent.
  size_t digits = 0, k = i;
  while (k < text.size() && IsDigit(text[k])) ++k, ++digits;
  if (k < text.size() && text[k] == '.') {
    ++k;
    while (k < text.size() && IsDigit(text[k])) ++k, ++digits;
  }
  if (digits == 0) return false;
  if (k < text.size() && (text[k] == 'e' || text[k] == 'E')) {
    ++k;
    if (k < text.size() && (text[k] == '+' || text[k] == '-')) ++k;
    const size_t exponent_start = k;
    while (k < text.size() && IsDigit(text[k])) ++k;
    if (k == exponent_start) return false;
  }
  if (k != text.size()) return false;
  const char* begin = text.data() + (text[0] == '+' ? 1 : 0);
  auto [ptr, ec] = std::from_chars(begin, text.data() + text.size(), *value);
  return ec == std::errc() && ptr == text.data() + text.size() && std::isfinite(*value);
}

std::string Excerpt(std::string_view text) {
  std::string out;
  for (char c : text.substr(0, 40)) {
    out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  }
  if (text.size() > 40) out += "...";
  return out;
}

std::string Lower(std::string_view text) {
  std::string s(text);
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string_view Trim(std::string_view text) {
  size_t b = 0, e = text.size();
  while (b < e && std::isspace(static_cast<unsigned char>(text[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(text[e - 1]))) --e;
  return text.substr(b, e - b);
}

char DetectSeparator(std::string_view line) {
  bool quoted = false;
  bool semicolon = false, tab = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    if (c == ',') return ',';
    semicolon = semicolon || c == ';';
    tab = tab || c == '\t';
  }
  return semicolon ? ';' : tab ? '\t' : ' ';
}

std::vector<std::string> SplitFields(std::string_view line, char separator) {
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false, any = false;
  auto flush = [&] {
    fields.emplace_back(quoted ? field : std::string(Trim(field)));
    field.clear();
    quoted = false;
    any = false;
  };
  const std::string_view trimmed = Trim(line);
  for (size_t i = 0; i < trimmed.size(); ++i) {
    const char c = trimmed[i];
    if (c == '"' && Trim(field).empty() && !quoted) {
      // A quoted field: up to the closing quote ("" is a quote).
      field.clear();
      quoted = true;
      any = true;
      for (++i; i < trimmed.size(); ++i) {
        if (trimmed[i] == '"') {
          if (i + 1 < trimmed.size() && trimmed[i + 1] == '"') {
            field += '"';
            ++i;
          } else {
            break;
          }
        } else {
          field += trimmed[i];
        }
      }
      continue;
    }
    const bool is_separator =
        separator == ' ' ? std::isspace(static_cast<unsigned char>(c)) != 0 : c == separator;
    if (is_separator) {
      if (separator == ' ' && !any && field.empty()) continue;  // A run of spaces.
      flush();
      continue;
    }
    if (!quoted) field += c;
    any = true;
  }
  if (any || !fields.empty()) flush();
  return fields;
}

bool ParseCsvNumber(std::string_view field, char separator, double* value) {
  if (ParseDecimal(field, value)) return true;
  if (separator != ';' && separator != '\t') return false;
  std::string text(Trim(field));
  const size_t comma = text.find(',');
  if (comma == std::string::npos || text.find(',', comma + 1) != std::string::npos ||
      text.find('.') != std::string::npos) {
    return false;
  }
  text[comma] = '.';
  return ParseDecimal(text, value);
}

bool IsNoReturn(std::string_view field) {
  const std::string lower = Lower(Trim(field));
  return lower.empty() || lower == "nan" || lower == "-nan" || lower == "+nan" || lower == ".nan";
}

bool IsCsvCommentOrBlank(std::string_view line) {
  const std::string_view t = Trim(line);
  return t.empty() || t[0] == '#' || t.substr(0, 2) == "//";
}

std::pair<std::string, std::string> CsvColumnName(const std::string& field) {
  std::string name = Lower(Trim(field)), unit;
  if (!name.empty() && (name.back() == ']' || name.back() == ')')) {
    const size_t open = name.find_last_of(name.back() == ']' ? '[' : '(');
    if (open != std::string::npos) {
      unit = std::string(Trim(name.substr(open + 1, name.size() - open - 2)));
      name = std::string(Trim(name.substr(0, open)));
    }
  } else if (const size_t u = name.find_last_of('_'); u != std::string::npos) {
    const std::string suffix = name.substr(u + 1);
    if (suffix == "mm" || suffix == "m" || suffix == "deg" || suffix == "rad") {
      unit = suffix;
      name = name.substr(0, u);
    }
  }
  return {name, unit};
}

}  // namespace import_text
}  // namespace spherecal
