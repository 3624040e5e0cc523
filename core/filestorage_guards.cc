// Checks of OpenCV FileStorage text before OpenCV parses it (see filestorage_guards.h).
#include "core/filestorage_guards.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <map>
#include <string_view>
#include <vector>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/import_text.h"

namespace spherecal::filestorage_guards {
using import_text::Excerpt;

namespace {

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

}  // namespace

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
}  // namespace spherecal::filestorage_guards
