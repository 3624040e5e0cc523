// Text helpers shared by the importers (core/import_*.cc): a source text that knows its lines,
// a small tokenizer for robot languages, strict number parsing and CSV field splitting. Every
// error is an InputError "FILE:LINE: what was expected".
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace spherecal {
namespace import_text {

// An input file's text, with CRLF and lone CR turned into LF and a UTF-8 byte order mark
// removed, and the offsets of its lines.
class SourceText {
 public:
  SourceText(std::string name, std::string text);

  const std::string& name() const { return name_; }
  const std::string& text() const { return text_; }
  int LineCount() const { return static_cast<int>(line_starts_.size()); }
  int LineAt(size_t offset) const;   // 1-based line of a byte offset.
  size_t LineStart(int line) const;  // Offset of a 1-based line.
  size_t LineEnd(int line) const;    // Offset of its '\n' (or the text's end).
  std::string_view Line(int line) const;

  // Throws InputError "NAME:LINE: message" (or "NAME: message" for line 0).
  [[noreturn]] void Fail(int line, const std::string& message) const;
  std::string Where(int line) const;  // "NAME:LINE".

 private:
  std::string name_;
  std::string text_;
  std::vector<size_t> line_starts_;
};

enum class TokenKind { kIdent, kNumber, kString, kPunct, kEnd };

// A token of a robot language. Numbers start with a digit or '.' and a digit and run over
// letters, digits and '.', so "1.2.3" or "12abc" is one (unreadable) number; a sign is a
// separate punctuation token. Strings keep their quotes out of `text`.
struct Token {
  TokenKind kind = TokenKind::kEnd;
  std::string_view text;
  size_t offset = 0;                  // Into SourceText::text().
  bool Is(std::string_view s) const;  // Same text; identifiers compare case-insensitively.
};

struct LexRules {
  std::vector<std::string> line_comments;  // E.g. {"!"} or {";"}: to the end of the line.
  bool single_quotes = false;              // '...' is a string.
  bool double_quotes = true;               // "..." is a string.
};

// Tokens of text()[begin, end), ending with one kEnd token at `end`. A string may not span
// lines (an unterminated one is an error naming its line).
std::vector<Token> Tokenize(const SourceText& source, size_t begin, size_t end,
                            const LexRules& rules);

// Walks a token vector.
class TokenCursor {
 public:
  TokenCursor(const SourceText& source, const std::vector<Token>& tokens, size_t begin = 0);

  const Token& Peek(size_t ahead = 0) const;
  const Token& Next();
  size_t position() const { return pos_; }
  void set_position(size_t pos) { pos_ = pos; }
  bool AtEnd() const { return Peek().kind == TokenKind::kEnd; }
  int Line() const;  // Line of the current token.

  // Consumes the next token if it Is(text).
  bool Accept(std::string_view text);
  // Consumes the next token, which must Is(text); otherwise fails "expected TEXT in WHAT".
  void Expect(std::string_view text, const std::string& what);
  // An optionally signed number; fails "WHAT: expected a number, got '...'".
  double ExpectNumber(const std::string& what);
  // An integer (optionally signed); fails like ExpectNumber.
  int ExpectInt(const std::string& what);
  // An identifier.
  std::string ExpectIdent(const std::string& what);

  // Fails at the current token's line.
  [[noreturn]] void Fail(const std::string& message) const;
  const SourceText& source() const { return source_; }

 private:
  const SourceText& source_;
  const std::vector<Token>& tokens_;
  size_t pos_;
};

// The whole of `text` (surrounding spaces allowed) is a finite decimal number: an optional
// sign, digits with an optional '.', an optional exponent ("-.384", "9E9", "+1.5e-3"). No hex,
// inf or nan.
bool ParseDecimal(std::string_view text, double* value);

// A short printable excerpt of untrusted text for a message.
std::string Excerpt(std::string_view text);

std::string Lower(std::string_view text);
std::string_view Trim(std::string_view text);

// CSV: the separator of a header or data line: ',' if present, else ';', else tab, else ' '
// (runs of spaces).
char DetectSeparator(std::string_view line);

// Splits a line at `separator` (runs of whitespace for ' '); fields are trimmed; "double
// quoted" fields may contain the separator ("" is a quote).
std::vector<std::string> SplitFields(std::string_view line, char separator);

// A CSV number: ParseDecimal, and with ';' or tab separators also a decimal comma ("1,5").
bool ParseCsvNumber(std::string_view field, char separator, double* value);

// True for an empty field or nan (any case, optionally signed): a sensor's "no return".
bool IsNoReturn(std::string_view field);

// True for a blank line or a comment line of a CSV ('#' or "//" first).
bool IsCsvCommentOrBlank(std::string_view line);

// A CSV header field as (name, unit), lower case: "X [mm]" -> ("x", "mm"), "y (m)" -> ("y",
// "m"), "rz_rad" -> ("rz", "rad"), "A" -> ("a", "").
std::pair<std::string, std::string> CsvColumnName(const std::string& field);

}  // namespace import_text
}  // namespace spherecal
