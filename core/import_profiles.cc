// Profile readers: OpenCV FileStorage (YAML/XML/JSON) and CSV; laser-plane axes; file lists.
#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string_view>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/import.h"
#include "core/import_text.h"
#include "core/session_io.h"

namespace spherecal {
namespace fs = std::filesystem;
using import_text::Excerpt;
using import_text::Lower;
using import_text::SourceText;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr double kMaxCoordinate = 1e7;  // As ReadSession's profile check.

// The extension that chooses the reader, without a trailing ".gz".
std::string ProfileExtension(const fs::path& path) {
  fs::path p = path;
  if (Lower(p.extension().string()) == ".gz") p = p.stem();
  return Lower(p.extension().string());
}

bool IsFileStorageExtension(const std::string& ext) {
  return ext == ".yaml" || ext == ".yml" || ext == ".xml" || ext == ".json";
}

bool IsCsvExtension(const std::string& ext) {
  return ext == ".csv" || ext == ".txt" || ext == ".tsv";
}

// Adds one row of `columns` values (NaN = no return) to the profile, in mm.
void AddRow(const double* v, double length_to_mm, std::size_t max_points, ImportedProfile* p,
            const std::string& where) {
  bool no_return = false;
  for (int k = 0; k < p->columns; ++k) no_return = no_return || std::isnan(v[k]);
  if (no_return) {
    ++p->skipped_points;
    return;
  }
  Eigen::Vector3d row = Eigen::Vector3d::Zero();
  for (int k = 0; k < p->columns; ++k) {
    if (!std::isfinite(v[k])) {
      throw InputError(where + ": " + FormatDouble(v[k]) + " is not a finite number");
    }
    if (!(std::abs(v[k]) <= kMaxCoordinate)) {
      throw InputError(where + ": " + FormatDouble(v[k]) +
                       " is out of range (|value| <= 1e7 expected)");
    }
    row[k] = v[k] * length_to_mm;
  }
  if (p->rows.size() >= max_points) {
    throw InputError(where + ": more than " + std::to_string(max_points) +
                     " points, the limit (raise it with --max-points)");
  }
  p->rows.push_back(row);
}

// A profile without points is an error: there is nothing to calibrate with.
void RequirePoints(const ImportedProfile& p, const std::string& where) {
  if (!p.rows.empty()) return;
  throw InputError(where + ": no points" +
                   (p.skipped_points > 0
                        ? " (only " + std::to_string(p.skipped_points) + " no-return points)"
                        : std::string()) +
                   "; expected the profile's x, y, z points");
}

// If an XML comment starts at *i, moves *i to its end ("-->", or the end of the text) and
// counts its line breaks into *line; true then.
bool SkipXmlComment(const std::string& text, size_t* i, int* line) {
  if (text.compare(*i, 4, "<!--") != 0) return false;
  const size_t end = text.find("-->", *i + 4);
  const size_t stop = end == std::string::npos ? text.size() : end;
  *line += static_cast<int>(std::count(text.begin() + static_cast<long>(*i),
                                       text.begin() + static_cast<long>(stop), '\n'));
  *i = stop;
  return true;
}

// Where the nesting of FileStorage text first exceeds `limit` levels, as a 1-based line, or 0.
// OpenCV's parsers recurse once per level, so deep nesting would overflow the stack; this counts
// without parsing and may over-count (brackets in comments), never under-count:
//   XML: elements ('<' can appear in no string or attribute, so every tag is real).
//   YAML: flow brackets outside quoted strings and keys, plus block levels (indentation, and on
//   one line each "- " marker and "key:" opening a nested value).
// JSON has its own count (JsonNestingExceeded).
int FileStorageNestingExceeded(const std::string& text, bool xml, int limit) {
  int line = 1;
  if (xml) {
    int depth = 0;
    for (size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '\n') ++line;
      if (text[i] != '<' || i + 1 >= text.size()) continue;
      if (SkipXmlComment(text, &i, &line)) continue;
      const char next = text[i + 1];
      if (next == '/') {
        --depth;
      } else if (next != '?' && next != '!') {
        const size_t close = text.find('>', i);
        if (close != std::string::npos && text[close - 1] == '/') continue;  // <empty/>
        if (++depth > limit) return line;
      }
    }
    return 0;
  }
  std::vector<size_t> levels;  // Columns of the block levels that may be open.
  int flow = 0;
  for (size_t b = 0; b < text.size(); ++line) {
    size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    const size_t next_line = e + 1;
    if (e > b && text[e - 1] == '\r') --e;
    size_t first = b;
    while (first < e && (text[first] == ' ' || text[first] == '\t')) ++first;
    if (first == e || text[first] == '#') {  // Blank or a whole-line comment: always skipped.
      b = next_line;
      continue;
    }
    auto push = [&](size_t column) {
      while (!levels.empty() && levels.back() >= column) levels.pop_back();
      levels.push_back(column);
    };
    push(first - b);
    bool comment = false;               // After " #": openers still count, closers do not.
    bool markers = true;                // Only "- " markers so far on this line.
    char previous = 0;                  // The previous non-space character on this line (0: none).
    auto value_after = [&](size_t k) {  // Column of the first non-space character after k.
      size_t v = k + 1;
      while (v < e && (text[v] == ' ' || text[v] == '\t')) ++v;
      return v - b;
    };
    for (size_t k = first; k < e; ++k) {
      const char c = text[k];
      if (c == ' ' || c == '\t') continue;
      if (markers && c == '-' && (k + 1 == e || text[k + 1] == ' ' || text[k + 1] == '\t')) {
        levels.push_back(value_after(k));
        previous = '-';
        continue;
      }
      markers = false;
      if (!comment && (c == '"' || c == '\'') &&
          (previous == 0 || previous == ':' || previous == ',' || previous == '[' ||
           previous == '{' || previous == '-')) {
        // A quoted string (or key) ends on this line at its closing quote; a key (at the line's
        // start, or after ',' or '{') also at a ':'. Unclosed, it is no string.
        size_t end = std::string::npos;
        for (size_t q = k + 1; q < e; ++q) {
          if (c == '"' && text[q] == '\\') {
            ++q;
          } else if (text[q] == c) {
            if (c == '\'' && q + 1 < e && text[q + 1] == '\'') {
              ++q;
            } else {
              end = q;
              break;
            }
          }
        }
        if (end != std::string::npos) {
          if (previous == 0 || previous == ',' || previous == '{') {
            const size_t colon = text.find(':', k + 1);
            if (colon < end) end = colon - 1;
          }
          k = end;
          previous = c;
          continue;
        }
      }
      if (c == '#' && k > first && (text[k - 1] == ' ' || text[k - 1] == '\t')) comment = true;
      if (c == ':') levels.push_back(value_after(k));
      if (c == '[' || c == '{') {
        if (++flow + static_cast<int>(levels.size()) > limit) return line;
      } else if ((c == ']' || c == '}') && !comment) {
        flow = std::max(0, flow - 1);
      }
      if (static_cast<int>(levels.size()) + flow > limit) return line;
      previous = c;
    }
    b = next_line;
  }
  return 0;
}

// Where the nesting of JSON text first exceeds `limit` levels, as a 1-based line, or 0: brackets
// outside strings ("...", '\\' escaping the next character, ending at their line at the latest)
// and outside the comments OpenCV's JSON reader skips ("//" to the line's end, "/* */"). Single
// quotes are no strings to it, so none here either.
int JsonNestingExceeded(const std::string& text, int limit) {
  int line = 1, depth = 0;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
    } else if (c == '"') {
      while (++i < text.size() && text[i] != '"' && text[i] != '\n') {
        if (text[i] == '\\') ++i;
      }
      if (i < text.size() && text[i] == '\n') --i;  // Counted next.
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '/') {
      i = std::min(text.size(), text.find('\n', i)) - 1;
    } else if (c == '/' && i + 1 < text.size() && text[i + 1] == '*') {
      const size_t end = std::min(text.size(), text.find("*/", i + 2));
      line += static_cast<int>(std::count(text.begin() + static_cast<long>(i),
                                          text.begin() + static_cast<long>(end), '\n'));
      i = end + 1;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return line;
    } else if (c == ']' || c == '}') {
      depth = std::max(0, depth - 1);
    }
  }
  return 0;
}

// Values in FileStorage text, at most: runs of characters between separators (spaces, commas,
// brackets, colons, tags). Counted before OpenCV parses the text, whose nodes take several
// times the text's size, so that a huge profile is refused before it fills memory.
size_t CountFileStorageValues(const std::string& text) {
  size_t n = 0;
  bool in_token = false;
  for (const char c : text) {
    const bool separator = std::isspace(static_cast<unsigned char>(c)) || c == ',' || c == '[' ||
                           c == ']' || c == '{' || c == '}' || c == ':' || c == '<' || c == '>';
    if (!separator && !in_token) ++n;
    in_token = !separator;
  }
  return n;
}

// Refuses a key given twice in one mapping, which OpenCV would read as one of the two silently:
// YAML block mappings (keys at the start of a line, "key:" at one indentation under one parent)
// and XML elements under one parent (except "_", OpenCV's sequence element).
void CheckFileStorageKeys(const std::string& text, bool xml, const std::string& file) {
  auto twice = [&](int line, const std::string& key, int first) {
    throw InputError(file + ":" + std::to_string(line) + ": key '" + Excerpt(key) +
                     "' given twice (first at line " + std::to_string(first) +
                     "); each key may appear once");
  };
  int line = 1;
  if (xml) {
    std::vector<std::map<std::string, int>> open(1);  // Child names of each open element.
    for (size_t i = 0; i < text.size(); ++i) {
      if (text[i] == '\n') ++line;
      if (text[i] != '<' || i + 1 >= text.size()) continue;
      if (SkipXmlComment(text, &i, &line)) continue;
      const char next = text[i + 1];
      if (next == '?' || next == '!') continue;
      if (next == '/') {
        if (open.size() > 1) open.pop_back();
        continue;
      }
      size_t e = i + 1;
      while (e < text.size() && (std::isalnum(static_cast<unsigned char>(text[e])) ||
                                 text[e] == '_' || text[e] == '-')) {
        ++e;
      }
      const std::string name = text.substr(i + 1, e - i - 1);
      if (name != "_" && !name.empty()) {
        auto [it, added] = open.back().emplace(name, line);
        if (!added) twice(line, name, it->second);
      }
      const size_t close = text.find('>', i);
      if (close == std::string::npos || text[close - 1] != '/') open.emplace_back();
    }
    return;
  }
  struct Level {
    size_t indent;
    std::map<std::string, int> keys;
  };
  std::vector<Level> levels;
  int flow = 0;  // Open flow brackets: keys inside flow collections are not checked.
  for (size_t b = 0; b < text.size(); ++line) {
    size_t e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    const std::string_view l = std::string_view(text).substr(b, e - b);
    b = e + 1;
    const size_t first = l.find_first_not_of(" \t\r");
    if (first == std::string_view::npos || l[first] == '#' || l[first] == '%' ||
        l.substr(first, 3) == "---" || l.substr(first, 3) == "...") {
      continue;
    }
    const bool in_flow = flow > 0;
    for (char c : l) flow = std::max(0, flow + (c == '[' || c == '{') - (c == ']' || c == '}'));
    if (in_flow) continue;
    while (!levels.empty() && levels.back().indent > first) levels.pop_back();
    if (l[first] == '-' || l[first] == '"' || l[first] == '\'' || l[first] == '[' ||
        l[first] == '{') {
      continue;  // A sequence element (a mapping inside one is not checked) or a flow value.
    }
    const size_t colon = l.find(':', first);
    if (colon == std::string_view::npos ||
        (colon + 1 < l.size() && l[colon + 1] != ' ' && l[colon + 1] != '\r')) {
      continue;
    }
    std::string key(import_text::Trim(l.substr(first, colon - first)));
    if (levels.empty() || levels.back().indent < first) levels.push_back(Level{first, {}});
    auto [it, added] = levels.back().keys.emplace(key, line);
    if (!added) twice(line, key, it->second);
  }
}

// Constant columns and the normal they decide.
void FindNormal(ImportedProfile* p) {
  if (p->rows.empty()) return;
  double scale = 0.0;
  Eigen::Vector3d lo = p->rows[0], hi = p->rows[0];
  for (const Eigen::Vector3d& r : p->rows) {
    lo = lo.cwiseMin(r);
    hi = hi.cwiseMax(r);
    scale = std::max(scale, r.head(p->columns).cwiseAbs().maxCoeff());
  }
  int constant = 0, which = -1;
  for (int k = 0; k < p->columns; ++k) {
    p->constant[k] = hi[k] - lo[k] <= 1e-9 * scale;
    if (p->constant[k]) ++constant, which = k;
  }
  if (p->columns == 3 && constant == 1 && p->rows.size() >= 2) {
    p->normal_axis = (*p->column_axes)[which];
  }
}

// "FILE(12): message" from OpenCV's parser -> "FILE:12: message".
// OpenCV 4.6 passes the parser's message as the exception's function name and the function's
// name as its message (FileStorage::Impl::parseError), so both are searched.
std::string FileStorageError(const std::string& file, const cv::Exception& e) {
  for (const std::string* text : {&e.func, &e.err}) {
    const std::string& err = *text;
    const size_t close = err.find("): ");
    const size_t open = close == std::string::npos ? close : err.rfind('(', close);
    if (open != std::string::npos && open + 1 < close &&
        std::all_of(err.begin() + static_cast<long>(open) + 1,
                    err.begin() + static_cast<long>(close),
                    [](unsigned char c) { return std::isdigit(c); })) {
      return file + ":" + err.substr(open + 1, close - open - 1) + ": " +
             Excerpt(err.substr(close + 3)) + " (not a readable OpenCV FileStorage file)";
    }
  }
  return file + ": not a readable OpenCV FileStorage file (" + Excerpt(e.err) + ")";
}

double NodeNumber(const cv::FileNode& n, const std::string& where) {
  if (n.isReal() || n.isInt()) return static_cast<double>(n);
  if (n.isString() && import_text::IsNoReturn(static_cast<std::string>(n))) return kNan;
  throw InputError(where + ": expected a number or .Nan");
}

bool IsMatrixNode(const cv::FileNode& n) {
  return n.isMap() && !n["rows"].empty() && !n["cols"].empty() && !n["data"].empty();
}

// Checks a matrix node's header against its data before OpenCV reads it: cv::read(FileNode,
// Mat) allocates rows x cols x channels first and compares with the data afterwards, takes a
// non-number rows as INT_MAX and a negative one as "read the sizes node" (an n-d matrix, whose
// sizes it copies into a fixed array of 32), so a small hostile file could make it allocate
// gigabytes or overrun that array. Requires integer rows, cols >= 0, a dt such as "d", "f" or
// "3d" (1 to 4 channels) and exactly rows x cols x channels data values, at most 3 per point.
void CheckMatrixHeader(const cv::FileNode& node, std::size_t max_points, const std::string& where) {
  const cv::FileNode rows = node["rows"], cols = node["cols"], dt = node["dt"];
  if (!rows.isInt() || !cols.isInt() || static_cast<int>(rows) < 0 || static_cast<int>(cols) < 0) {
    throw InputError(where + ": rows and cols must be non-negative integers");
  }
  const std::string type = dt.isString() ? static_cast<std::string>(dt) : std::string();
  const size_t digits = type.find_first_not_of("0123456789");
  const int channels = digits == 0 ? 1 : digits <= 1 ? type[0] - '0' : 0;
  if (type.empty() || digits == std::string::npos || digits + 1 != type.size() ||
      std::string("ucwsifdh").find(type[digits]) == std::string::npos || channels < 1 ||
      channels > 4) {
    throw InputError(where + ": dt '" + Excerpt(type) +
                     "': expected a matrix element type such as d, f or 3d");
  }
  const uint64_t values = static_cast<uint64_t>(static_cast<int>(rows)) *
                          static_cast<uint64_t>(static_cast<int>(cols)) *
                          static_cast<uint64_t>(channels);
  const size_t data = node["data"].size();
  if (data > 3 * static_cast<uint64_t>(max_points)) {
    throw InputError(where + ": more than " + std::to_string(max_points) +
                     " points, the limit (raise it with --max-points)");
  }
  if (values != data) {
    throw InputError(where + ": a " + std::to_string(static_cast<int>(rows)) + "x" +
                     std::to_string(static_cast<int>(cols)) + " matrix of " + type + " needs " +
                     std::to_string(values) + " values; data has " + std::to_string(data));
  }
}

// Defects of OpenCV's YAML parser (4.6, and master as of 2025), avoided by refusing their
// inputs first:
// - it assumes that a document's top-level collection ends at "...", "---" or the end of the
//   text and then skips three characters: a top level that starts indented (a less indented
//   line ends it) or a flow collection, or content on the "---" line itself, makes it skip
//   into stale buffer bytes and loop forever, allocating;
// - between documents it loops forever (without allocating) on a line that starts with '-'
//   but is not "---";
// - for an empty key (a line whose first character is ':') it scans backwards over the spaces
//   before the ':' past the start of its line buffer (a heap over-read) and then constructs a
//   std::string of negative length (std::length_error).
// So: directives and one optional "---" line (nothing after it but a comment), then one
// document whose first content line is a key in column 1, no line starting with ':', and after
// a "---" or "..." line in column 1 that ends it, only comments.
void CheckYamlDocumentStarts(const std::string& text, const std::string& file) {
  enum class State { kPreamble, kAfterStart, kContent, kEnded } state = State::kPreamble;
  int line = 0;
  auto fail = [&](const std::string& message) {
    throw InputError(file + ":" + std::to_string(line) + ": " + message);
  };
  // OpenCV reads the text a line (to '\n') at a time; a NUL ends the text, and a CR ends the
  // line's content: the rest of that line is never parsed.
  const std::string_view all(text.data(), std::min(text.size(), text.find('\0')));
  for (size_t pos = 0; pos < all.size();) {
    size_t end = all.find('\n', pos);
    if (end == std::string_view::npos) end = all.size();
    std::string_view l = all.substr(pos, end - pos);
    l = l.substr(0, l.find('\r'));
    pos = end + 1;
    ++line;
    const size_t k = l.find_first_not_of(' ');
    if (k == std::string_view::npos || l[k] == '#') continue;
    if (state == State::kPreamble && l[k] == '%') continue;  // A directive.
    if (k == 0 && (l.substr(0, 3) == "---" || l.substr(0, 3) == "...")) {
      const size_t rest = l.find_first_not_of(' ', 3);
      if (rest != std::string_view::npos && l[rest] != '#') {
        fail("content after '" + std::string(l.substr(0, 3)) +
             "' on the same line; start the document on the next line");
      }
      if (state == State::kPreamble && l[0] == '-') {
        state = State::kAfterStart;
      } else if (state == State::kContent) {
        state = State::kEnded;
      } else {
        fail("'" + std::string(l.substr(0, 3)) + "' before the document's content");
      }
      continue;
    }
    if (state == State::kEnded) {
      fail("a second YAML document; a profile file holds one (the first is read)");
    }
    if (l[k] == ':') fail("an empty key (':' at column " + std::to_string(k + 1) + ")");
    if (state != State::kContent) {
      if (k > 0) {
        fail("the top level of a YAML document must start in column 1, not " +
             std::to_string(k + 1));
      }
      if (!std::isalnum(static_cast<unsigned char>(l[0])) && l[0] != '_') {
        fail(
            "expected a map of named nodes at the top level (e.g. 'profile: !!opencv-matrix'), "
            "got '" +
            Excerpt(l.substr(0, 20)) + "'");
      }
      state = State::kContent;
    }
  }
}

// Refuses a CR that does not end its line (LF and CRLF line ends are fine). OpenCV's parsers
// read the text a line (to LF) at a time and take a CR for the line's end: what follows a CR on
// its line is never parsed, while the checks here would read it, so a '<!--', a quote or a
// bracket after a CR could hide from them what OpenCV does parse (an XML attribute's '=' at the
// end, deep nesting, a base64 node). A file with CR-only line ends was one line to OpenCV.
void CheckLineEnds(const std::string& text, const std::string& file) {
  for (size_t at = text.find('\r'); at != std::string::npos; at = text.find('\r', at + 1)) {
    if (at + 1 < text.size() && text[at + 1] == '\n') continue;
    if (at + 1 == text.size()) return;  // A CR at the very end hides nothing.
    const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
    throw InputError(file + ":" + std::to_string(line) +
                     ": a carriage return (CR) inside a line; expected LF or CRLF line ends "
                     "(OpenCV would read nothing after it on its line)");
  }
}

// OpenCV's base64 reader (cv::FileStorage::BASE64 output) spins forever on a header of zero
// bytes ("$base64$AAAA..."), so base64-encoded nodes are refused, in every format, before it runs.
constexpr const char* kBase64Refused =
    "base64-encoded data (written with cv::FileStorage::BASE64) is not read; write the profile "
    "as text, OpenCV's default";

// Refuses base64-encoded nodes of JSON ("\"$base64$") and YAML: any tag (a word starting with
// '!') that names binary, as OpenCV reads "!!binary", "!^binary" and
// "!<tag:yaml.org,2002:binary>" alike. Strict: such a word in a comment or a string is refused too.
void CheckNoBase64(const std::string& text, bool json, const std::string& file) {
  size_t at = std::string::npos;
  if (json) {
    at = text.find("\"$base64$");
  } else {
    for (size_t tag = text.find('!'); tag != std::string::npos && at == std::string::npos;
         tag = text.find('!', tag + 1)) {
      const size_t end = std::min(text.size(), text.find_first_of(" \t\r\n", tag));
      if (text.substr(tag, end - tag).find("binary") != std::string::npos) at = tag;
    }
  }
  if (at == std::string::npos) return;
  const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n');
  throw InputError(file + ":" + std::to_string(line) + ": " + kBase64Refused);
}

// Refuses an XML attribute whose quoted value does not start on the line of its '=' (after
// spaces or tabs only). OpenCV's XML parser reads the line after such a '=' without checking that
// there is one: at the end of the text it dereferences a null pointer (a crash, not an error).
// Its lines end at '\n', and a '\r' ends what it reads of one, so "b=\r\"1\"" on the last line
// crashes as well (a NUL is refused before, by CheckUtf8Text). Also refuses type_id="binary", a
// base64-encoded element (kBase64Refused). Tags are found as in
// FileStorageNestingExceeded; inside a tag, quoted values are skipped, so a '=' or '>' in one is
// not taken for markup.
void CheckXmlAttributeValues(const std::string& text, const std::string& file) {
  int line = 1;
  for (size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n') ++line;
    if (text[i] != '<') continue;
    if (SkipXmlComment(text, &i, &line)) continue;
    size_t name_begin = std::string::npos, name_end = std::string::npos, k = i + 1;
    for (; k < text.size() && text[k] != '>'; ++k) {
      const char c = text[k];
      if (c == '\n') ++line;
      if (c == '"' || c == '\'') {  // A quoted value: skipped to its closing quote, on its line
        // (OpenCV's ends there too, with an error).
        while (++k < text.size() && text[k] != c && text[k] != '\n') {
        }
        if (k < text.size() && text[k] == '\n') --k;  // Counted next.
        continue;
      }
      if (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-') {
        if (name_end != k) name_begin = k;
        name_end = k + 1;
        continue;
      }
      if (c != '=') continue;
      size_t v = k + 1;
      while (v < text.size() && (text[v] == ' ' || text[v] == '\t')) ++v;
      const std::string name = name_begin == std::string::npos
                                   ? std::string()
                                   : text.substr(name_begin, name_end - name_begin);
      if (v < text.size() && (text[v] == '"' || text[v] == '\'')) {
        if (name == "type_id" && text.compare(v + 1, 7, "binary" + std::string(1, text[v])) == 0) {
          throw InputError(file + ":" + std::to_string(line) + ": " + kBase64Refused);
        }
        k = v - 1;  // The quoted value is skipped next.
        continue;
      }
      throw InputError(file + ":" + std::to_string(line) + ": attribute '" + Excerpt(name) +
                       "': expected a quoted value after '=' on the same line, e.g. " +
                       (name.empty() ? std::string("type_id") : Excerpt(name)) + "=\"...\"");
    }
    i = k;  // The tag's '>' (its line breaks are counted).
  }
}

ImportedProfile ReadFileStorage(const fs::path& path, const ProfileReadOptions& o) {
  const std::string file = path.string();
  const std::string ext = ProfileExtension(path);
  cv::FileStorage storage;
  {  // The text is freed once OpenCV holds its copy (a profile may be 256 MiB).
    // Read here, so that the text is checked before OpenCV parses it: UTF-8, no byte order mark
    // (OpenCV cannot read one), nesting and keys given twice (OpenCV keeps one silently).
    std::string text = ReadFileLimited(path, o.max_bytes, "--max-profile-mib");
    if (import_text::Trim(text).empty()) {
      throw InputError(file + ": empty file; expected an OpenCV FileStorage " +
                       std::string(ext == ".xml"    ? "XML"
                                   : ext == ".json" ? "JSON"
                                                    : "YAML") +
                       " file with the profile's points");
    }
    CheckUtf8Text(text, file);
    CheckLineEnds(text, file);
    if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.erase(0, 3);
    if (const int line = ext == ".json"
                             ? JsonNestingExceeded(text, o.max_nesting)
                             : FileStorageNestingExceeded(text, ext == ".xml", o.max_nesting)) {
      throw InputError(file + ":" + std::to_string(line) + ": nesting deeper than " +
                       std::to_string(o.max_nesting) + (o.max_nesting == 1 ? " level" : " levels") +
                       ", the limit (raise it with --max-nesting)");
    }
    CheckFileStorageKeys(text, ext == ".xml", file);
    if (const size_t values = CountFileStorageValues(text); values > 3 * o.max_points + 4096) {
      throw InputError(file + ": " + std::to_string(values) + " values, more than " +
                       std::to_string(o.max_points) +
                       " points of 3 coordinates, the limit (raise it with --max-points)");
    }
    if (ext == ".xml") CheckXmlAttributeValues(text, file);
    if (ext != ".xml") CheckNoBase64(text, ext == ".json", file);
    if (ext != ".xml" && ext != ".json") CheckYamlDocumentStarts(text, file);
    const int format = ext == ".xml"    ? cv::FileStorage::FORMAT_XML
                       : ext == ".json" ? cv::FileStorage::FORMAT_JSON
                                        : cv::FileStorage::FORMAT_YAML;
    try {
      storage.open(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | format);
    } catch (const cv::Exception& e) {
      throw InputError(FileStorageError(file, e));
    }
  }
  if (!storage.isOpened()) {
    throw InputError(file + ": not a readable OpenCV FileStorage file (YAML, XML or JSON)");
  }
  const cv::FileNode root = storage.root();
  if (!root.isMap()) {  // keys() would throw a cv::Exception.
    throw InputError(file + ": the top level is not a map of named nodes; expected e.g. " +
                     "'profile: !!opencv-matrix'");
  }
  std::vector<std::string> candidates, keys = root.keys();
  for (const std::string& k : keys) {
    if (IsMatrixNode(root[k]) || root[k].isSeq()) candidates.push_back(k);
  }
  std::string key = o.key;
  std::string names;
  for (const std::string& k : keys) names += (names.empty() ? "" : ", ") + k;
  if (key.empty()) {
    if (candidates.size() == 1) key = candidates[0];
    for (const char* preferred : {"profile", "scan_line", "points", "line", "data"}) {
      if (key.empty() && std::count(candidates.begin(), candidates.end(), preferred)) {
        key = preferred;
      }
    }
    if (key.empty()) {
      throw InputError(file + ": " +
                       (candidates.empty() ? "no matrix or sequence node"
                                           : "several nodes could hold the profile") +
                       " (nodes: " + (names.empty() ? "none" : Excerpt(names)) +
                       "); name the node holding the x,y,z points");
    }
  } else if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
    throw InputError(file + ": no node '" + Excerpt(key) + "' (nodes: " + Excerpt(names) + ")");
  }
  const cv::FileNode node = root[key];
  const std::string where = file + ": node '" + key + "'";
  ImportedProfile p;
  p.path = file;
  const std::string kind = ProfileExtension(path) == ".xml"    ? "XML"
                           : ProfileExtension(path) == ".json" ? "JSON"
                                                               : "YAML";
  if (IsMatrixNode(node)) {
    CheckMatrixHeader(node, o.max_points, where);
    const cv::FileNode data = node["data"];
    size_t index = 0;
    for (cv::FileNodeIterator it = data.begin(); it != data.end(); ++it, ++index) {
      const cv::FileNode e = *it;
      if (!e.isReal() && !e.isInt()) {
        throw InputError(where + ": data element " + std::to_string(index) +
                         ": expected a number, got " +
                         (e.isString() ? "'" + Excerpt(static_cast<std::string>(e)) + "'"
                                       : std::string("a collection")));
      }
    }
    cv::Mat m;
    try {
      node >> m;
    } catch (const cv::Exception& e) {
      throw InputError(where + ": not a readable matrix (" + Excerpt(e.err) + ")");
    }
    if (m.channels() > 1 && m.channels() <= 3) m = m.reshape(1, static_cast<int>(m.total()));
    if ((m.rows == 2 || m.rows == 3) && m.cols > 3) m = m.t();
    if (!m.empty() && m.cols != 2 && m.cols != 3) {
      throw InputError(where + ": a " + std::to_string(m.rows) + "x" + std::to_string(m.cols) +
                       " matrix; expected Nx3 (x, y, z) or Nx2");
    }
    p.columns = m.empty() ? 3 : m.cols;
    p.format = "OpenCV " + kind + " node '" + key + "' (" + std::to_string(m.rows) + "x" +
               std::to_string(p.columns) + " matrix)";
    cv::Mat d;
    m.convertTo(d, CV_64F);
    for (int r = 0; r < d.rows; ++r) {
      AddRow(d.ptr<double>(r), o.length_to_mm, o.max_points, &p,
             where + " row " + std::to_string(r));
    }
  } else if (node.isSeq()) {
    const size_t n = node.size();
    const bool nested = n > 0 && node[0].isSeq();
    p.columns = nested ? static_cast<int>(node[0].size()) : 3;
    if (p.columns != 2 && p.columns != 3) {
      throw InputError(where + ": element 0 has " + std::to_string(p.columns) +
                       " numbers; expected [x, y, z] (or two)");
    }
    if (!nested && n % 3 != 0) {
      throw InputError(where + ": " + std::to_string(n) +
                       " numbers, not a multiple of 3 (a flat list of x, y, z triples)");
    }
    p.format = "OpenCV " + kind + " node '" + key + "' (sequence of " +
               std::to_string(nested ? n : n / 3) + " points)";
    if ((nested ? n : n / 3) > o.max_points) {
      throw InputError(where + ": " + std::to_string(nested ? n : n / 3) +
                       " points, more than the limit of " + std::to_string(o.max_points) +
                       " (raise it with --max-points)");
    }
    // Iterators: FileNode's operator[] walks the sequence from its start each time.
    double v[3];
    size_t i = 0;
    for (cv::FileNodeIterator it = node.begin(); it != node.end(); i += nested ? 1 : 3) {
      const std::string at = where + " element " + std::to_string(i);
      if (nested) {
        const cv::FileNode e = *it;
        ++it;
        if (!e.isSeq() || static_cast<int>(e.size()) != p.columns) {
          throw InputError(at + ": expected " + std::to_string(p.columns) +
                           " numbers like element 0");
        }
        int k = 0;
        for (cv::FileNodeIterator c = e.begin(); c != e.end() && k < 3; ++c) {
          v[k++] = NodeNumber(*c, at);
        }
      } else {
        for (int k = 0; k < 3; ++k, ++it) v[k] = NodeNumber(*it, at);
      }
      AddRow(v, o.length_to_mm, o.max_points, &p, at);
    }
  } else {
    throw InputError(where + ": expected a matrix (!!opencv-matrix) or a sequence of points");
  }
  RequirePoints(p, where);
  if (p.columns == 3) p.column_axes = std::array<int, 3>{0, 1, 2};
  return p;
}

ImportedProfile ReadCsv(const fs::path& path, const ProfileReadOptions& o) {
  const SourceText src(path.string(), ReadFileLimited(path, o.max_bytes, "--max-profile-mib"));
  ImportedProfile p;
  p.path = path.string();
  int first = 1;
  while (first <= src.LineCount() && import_text::IsCsvCommentOrBlank(src.Line(first))) ++first;
  if (first > src.LineCount()) src.Fail(0, "empty file; expected two or three columns of points");
  const char sep = import_text::DetectSeparator(src.Line(first));
  const std::vector<std::string> head = import_text::SplitFields(src.Line(first), sep);
  p.columns = static_cast<int>(head.size());
  if (p.columns != 2 && p.columns != 3) {
    src.Fail(first,
             "expected 2 or 3 columns (e.g. y,z or x,y,z), got " + std::to_string(head.size()));
  }
  bool header = false;
  for (const std::string& f : head) {
    double v;
    header = header || !(import_text::ParseCsvNumber(f, sep, &v) || import_text::IsNoReturn(f));
  }
  double length_to_mm = o.length_to_mm;
  std::string header_units;
  if (header) {
    std::array<int, 3> axes = {-1, -1, -1};
    // Units in the header ("y [m]", "z_mm") are honoured; columns that disagree, or a unit on
    // some columns only, are refused (issue 20 #10: metres were read as millimetres).
    int with_unit = 0;
    for (int k = 0; k < p.columns; ++k) {
      const auto [column, unit] = import_text::CsvColumnName(head[k]);
      if (unit.empty()) continue;
      if (unit != "mm" && unit != "m") {
        src.Fail(first, "header column '" + Excerpt(head[k]) + "': unit '" + Excerpt(unit) +
                            "' is not mm or m");
      }
      if (!header_units.empty() && unit != header_units) {
        src.Fail(first, "the header's units disagree (" + header_units + " and " + unit +
                            "); give every column the same unit");
      }
      header_units = unit;
      ++with_unit;
    }
    if (with_unit > 0 && with_unit < p.columns) {
      src.Fail(first, "the header gives a unit (" + header_units +
                          ") for some columns only; give every column its unit, or none");
    }
    if (!header_units.empty()) length_to_mm = header_units == "m" ? 1000.0 : 1.0;
    for (int k = 0; k < p.columns; ++k) {
      const std::string name = Lower(import_text::Trim(head[k]));
      const std::string base = name.substr(0, name.find_first_of(" [(_"));
      if (base != "x" && base != "y" && base != "z") {
        src.Fail(first, "header column '" + Excerpt(head[k]) + "' is not x, y or z");
      }
      axes[k] = base[0] - 'x';
      for (int j = 0; j < k; ++j) {
        if (axes[j] == axes[k]) src.Fail(first, "header names axis " + base + " twice");
      }
    }
    if (p.columns == 2) axes[2] = 3 - axes[0] - axes[1];
    p.column_axes = axes;
  } else if (p.columns == 3) {
    p.column_axes = std::array<int, 3>{0, 1, 2};
  }
  for (int l = header ? first + 1 : first; l <= src.LineCount(); ++l) {
    if (import_text::IsCsvCommentOrBlank(src.Line(l))) continue;
    std::vector<std::string> fields = import_text::SplitFields(src.Line(l), sep);
    while (static_cast<int>(fields.size()) > p.columns && fields.back().empty()) fields.pop_back();
    if (static_cast<int>(fields.size()) != p.columns) {
      src.Fail(l, "expected " + std::to_string(p.columns) + " values like line " +
                      std::to_string(first) + ", got " + std::to_string(fields.size()));
    }
    double v[3];
    for (int k = 0; k < p.columns; ++k) {
      if (import_text::IsNoReturn(fields[k])) {
        v[k] = kNan;
      } else if (!import_text::ParseCsvNumber(fields[k], sep, &v[k])) {
        src.Fail(l, "column " + std::to_string(k + 1) + ": expected a number, empty or nan, got '" +
                        Excerpt(fields[k]) + "'");
      }
    }
    AddRow(v, length_to_mm, o.max_points, &p, src.Where(l));
  }
  RequirePoints(p, src.name());
  p.format = "CSV, " + std::to_string(p.columns) + " columns" + (header ? "" : ", no header") +
             (header_units.empty() ? "" : ", " + header_units + " from the header");
  return p;
}

// Column of `axis` in a profile, or -1.
int ColumnOf(const ImportedProfile& p, int axis) {
  if (!p.column_axes) return -1;
  for (int k = 0; k < p.columns; ++k) {
    if ((*p.column_axes)[k] == axis) return k;
  }
  return -1;
}

bool HasWildcard(const std::string& s) { return s.find_first_of("*?[") != std::string::npos; }

}  // namespace

ImportedProfile ReadProfileFile(const fs::path& path, const ProfileReadOptions& options) {
  if (Lower(path.extension().string()) == ".gz") {
    // OpenCV would decompress a .yml.gz itself, past every check of ReadFileStorage: the size
    // limit would apply to the compressed bytes (a gzip bomb), and the text its parser hangs or
    // overflows on would not be seen first. Core links no zlib of its own.
    throw InputError(path.string() +
                     ": compressed (.gz) profiles are not read, because the checks of size, "
                     "nesting and structure cannot see inside them; decompress first (gunzip -k)");
  }
  const std::string ext = ProfileExtension(path);
  ImportedProfile p;
  if (IsFileStorageExtension(ext)) {
    try {
      p = ReadFileStorage(path, options);
    } catch (const InputError&) {
      throw;
    } catch (const cv::Exception& e) {  // A FileNode accessor's assertion on a malformed file.
      throw InputError(path.string() + ": not a readable OpenCV FileStorage file (" +
                       Excerpt(e.err) + ")");
    } catch (const std::exception& e) {  // E.g. std::length_error from OpenCV's parsers.
      throw InputError(path.string() + ": not a readable OpenCV FileStorage file (" +
                       Excerpt(e.what()) + ")");
    }
  } else if (IsCsvExtension(ext)) {
    p = ReadCsv(path, options);
  } else {
    throw InputError(path.string() + ": unknown profile format '" + Excerpt(ext) +
                     "': expected OpenCV FileStorage (.yaml, .yml, .xml, .json) or .csv/.txt");
  }
  FindNormal(&p);
  if (p.columns == 2 && p.column_axes) p.normal_axis = (*p.column_axes)[2];
  return p;
}

std::array<int, 2> ChooseProfileAxes(const std::vector<ImportedProfile>& profiles,
                                     const std::optional<std::array<int, 2>>& forced,
                                     std::vector<std::string>* warnings) {
  std::array<int, 2> axes = {1, 2};
  int normal = -1;
  if (forced) {
    axes = *forced;
    normal = 3 - axes[0] - axes[1];
    for (const ImportedProfile& p : profiles) {
      const int col = ColumnOf(p, normal);
      if (p.columns == 3 && col >= 0 && !p.constant[col] && !p.rows.empty()) {
        warnings->push_back(p.path + ": the " + AxisName(normal) +
                            " column (dropped as the laser-plane normal) is not constant");
        break;
      }
    }
  } else {
    const ImportedProfile* decider = nullptr;
    for (const ImportedProfile& p : profiles) {
      if (!p.normal_axis) continue;
      if (!decider) decider = &p;
      if (*p.normal_axis != *decider->normal_axis) {
        throw InputError(p.path + ": the laser-plane normal (the constant column) is " +
                         AxisName(*p.normal_axis) + ", but " + AxisName(*decider->normal_axis) +
                         " in " + decider->path + "; profiles must share their axes");
      }
    }
    if (decider) {
      normal = *decider->normal_axis;
      axes = normal == 0   ? std::array<int, 2>{1, 2}
             : normal == 1 ? std::array<int, 2>{0, 2}
                           : std::array<int, 2>{0, 1};
    } else {
      for (const ImportedProfile& p : profiles) {
        if (p.columns != 3) continue;
        std::string constant;
        for (int k = 0; k < 3; ++k) {
          if (p.constant[k]) constant += (constant.empty() ? "" : " and ") + AxisName(k);
        }
        throw InputError(p.path + ": cannot tell the laser-plane normal: " +
                         (constant.empty() ? "no column is constant"
                                           : "columns " + constant + " are all constant") +
                         "; give the profile axes (e.g. y,z)");
      }
      warnings->push_back("profiles have two columns and no header: taken as sensor y,z");
      normal = 0;
    }
  }
  for (const ImportedProfile& p : profiles) {
    const int col = ColumnOf(p, normal);
    if (p.columns == 3 && col >= 0 && !p.rows.empty() && std::abs(p.rows[0][col]) > 1e-6) {
      warnings->push_back(p.path + ": the laser plane is at " + AxisName(normal) + " = " +
                          FormatDouble(p.rows[0][col]) +
                          " mm, not 0: the hand-eye is found for a sensor frame moved onto the "
                          "laser plane");
      break;
    }
  }
  for (const ImportedProfile& p : profiles) ProfileInPlane(p, axes);  // Checks two-column headers.
  return axes;
}

std::vector<Eigen::Vector2d> ProfileInPlane(const ImportedProfile& p,
                                            const std::array<int, 2>& axes) {
  int c0 = 0, c1 = 1;
  if (p.column_axes) {
    c0 = ColumnOf(p, axes[0]);
    c1 = ColumnOf(p, axes[1]);
    if (c0 < 0 || c1 < 0 || c0 >= p.columns || c1 >= p.columns) {
      std::string names;
      for (int k = 0; k < p.columns; ++k) names += (k ? "," : "") + AxisName((*p.column_axes)[k]);
      throw InputError(p.path + ": the columns are " + names + ", which do not include the " +
                       "profile axes " + AxisName(axes[0]) + "," + AxisName(axes[1]));
    }
  }
  std::vector<Eigen::Vector2d> points;
  points.reserve(p.rows.size());
  for (const Eigen::Vector3d& r : p.rows) points.emplace_back(r[c0], r[c1]);
  return points;
}

std::vector<fs::path> ListProfileFiles(const std::vector<std::string>& arguments) {
  std::vector<fs::path> files;
  auto listed = [](const fs::path& dir, const auto& keep) {
    std::vector<fs::path> out;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (!name.empty() && name[0] != '.' && entry.is_regular_file(ec) && keep(name)) {
        out.push_back(entry.path());
      }
    }
    return out;
  };
  for (const std::string& arg : arguments) {
    const fs::path path(arg);
    std::error_code ec;
    std::vector<fs::path> found;
    if (HasWildcard(path.filename().string())) {
      const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
      if (HasWildcard(dir.string())) {
        throw InputError(arg + ": only the file name may contain wildcards");
      }
      const std::string pattern = path.filename().string();
      found = listed(dir, [&](const std::string& name) {
        return fnmatch(pattern.c_str(), name.c_str(), 0) == 0;
      });
      if (found.empty()) throw InputError(arg + ": no file matches");
    } else if (fs::is_directory(path, ec)) {
      found = listed(path, [](const std::string& name) {
        const std::string ext = ProfileExtension(name);
        return IsFileStorageExtension(ext) || IsCsvExtension(ext);
      });
      if (found.empty()) {
        throw InputError(arg + ": no profile files (.yaml, .yml, .xml, .json, .csv, .txt) in it");
      }
    } else if (fs::is_regular_file(path, ec)) {
      found.push_back(path);
    } else {
      throw InputError(arg + ": not found");
    }
    files.insert(files.end(), found.begin(), found.end());
  }
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return NaturalLess(a.string(), b.string());
  });
  std::set<fs::path> seen;
  for (const fs::path& f : files) {
    if (!seen.insert(fs::weakly_canonical(f)).second) {
      throw InputError(f.string() + ": given twice");
    }
  }
  return files;
}

}  // namespace spherecal
