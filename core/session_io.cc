#include "core/session_io.h"

#include <sys/stat.h>

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_output.h"
#include "core/parallel.h"

namespace spherecal {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

std::string_view TrimView(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

// A profile field that means "no return": empty, nan or -nan in any case.
bool IsNoReturn(std::string_view field) {
  if (field.empty()) return true;
  if (field[0] == '-') field.remove_prefix(1);
  return field.size() == 3 && std::tolower(static_cast<unsigned char>(field[0])) == 'n' &&
         std::tolower(static_cast<unsigned char>(field[1])) == 'a' &&
         std::tolower(static_cast<unsigned char>(field[2])) == 'n';
}

// A short, printable excerpt of untrusted text for an error message.
std::string Excerpt(const std::string& s) {
  std::string out;
  for (char c : s.substr(0, 40)) {
    out += (std::isprint(static_cast<unsigned char>(c)) ? c : '?');
  }
  if (s.size() > 40) out += "...";
  return out;
}

const char* JsonTypeName(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::object:
      return "an object";
    case json::value_t::array:
      return "an array";
    case json::value_t::string:
      return "a string";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::discarded:
      return "invalid";
    default:
      return "a number";
  }
}

// Where the nesting of JSON text first exceeds `limit` levels (brackets outside strings, counted
// without parsing, so that a hostile file cannot exhaust the parser), or npos.
size_t JsonNestingExceeded(const std::string& text, int limit) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > limit) return i;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return std::string::npos;
}

long LineOf(const std::string& text, size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + std::count(text.begin(), text.begin() + static_cast<long>(offset), '\n');
}

// Finds the first key that appears twice in one JSON object (nlohmann keeps the last silently),
// as a field path such as "samples[3].pose". Runs as a SAX pass over text that parses.
class DuplicateKeyFinder {
 public:
  using string_t = json::string_t;
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using binary_t = json::binary_t;

  const std::string& duplicate() const { return duplicate_; }

  bool null() { return Value(); }
  bool boolean(bool) { return Value(); }
  bool number_integer(number_integer_t) { return Value(); }
  bool number_unsigned(number_unsigned_t) { return Value(); }
  bool number_float(number_float_t, const string_t&) { return Value(); }
  bool string(string_t&) { return Value(); }
  bool binary(binary_t&) { return Value(); }
  bool start_object(std::size_t) {
    Value();
    stack_.push_back(Frame{false, 0, std::string(), {}});
    return true;
  }
  bool key(string_t& k) {
    Frame& top = stack_.back();
    top.key = k;
    if (!top.keys.insert(k).second) {
      duplicate_ = Path();
      return false;
    }
    return true;
  }
  bool end_object() {
    stack_.pop_back();
    return true;
  }
  bool start_array(std::size_t) {
    Value();
    stack_.push_back(Frame{true, 0, std::string(), {}});
    return true;
  }
  bool end_array() {
    stack_.pop_back();
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) {
    return false;
  }

 private:
  struct Frame {
    bool array;
    std::size_t count;  // Elements seen so far (arrays).
    std::string key;    // The current key (objects).
    std::set<std::string> keys;
  };

  bool Value() {
    if (!stack_.empty() && stack_.back().array) ++stack_.back().count;
    return true;
  }

  std::string Path() const {
    std::string path;
    for (const Frame& f : stack_) {
      if (f.array) {
        path += "[" + std::to_string(f.count - 1) + "]";
      } else {
        path += (path.empty() ? "" : ".") + Excerpt(f.key);
      }
    }
    return path;
  }

  std::vector<Frame> stack_;
  std::string duplicate_;
};

// Printable text of a message from the JSON parser (which may quote raw input bytes).
std::string Printable(const std::string& s, size_t max = 160) {
  std::string out;
  for (char c : s.substr(0, max)) out += std::isprint(static_cast<unsigned char>(c)) ? c : '?';
  if (s.size() > max) out += "...";
  return out;
}

// Strict number parse: the whole (trimmed) field must be a finite decimal number.
bool ParseNumber(std::string_view field, double* value) {
  const std::string_view t = TrimView(field);
  if (t.empty()) return false;
  const char* begin = t.data();
  const char* end = t.data() + t.size();
  if (*begin == '+') ++begin;  // from_chars does not accept a leading '+'.
  auto [ptr, ec] = std::from_chars(begin, end, *value);
  return ec == std::errc() && ptr == end && std::isfinite(*value);
}

class JsonReader {
 public:
  explicit JsonReader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& message) const {
    throw InputError(file_ + ": " + field + ": " + message);
  }

  const json& Require(const json& obj, const std::string& key, const std::string& field) const {
    auto it = obj.find(key);
    if (it == obj.end()) Fail(field, "missing (required)");
    return *it;
  }

  std::string String(const json& j, const std::string& field) const {
    if (!j.is_string()) Fail(field, std::string("expected a string, got ") + JsonTypeName(j));
    return j.get<std::string>();
  }

  double Number(const json& j, const std::string& field) const {
    if (!j.is_number()) Fail(field, std::string("expected a number, got ") + JsonTypeName(j));
    const double v = j.get<double>();
    if (!std::isfinite(v)) Fail(field, "expected a finite number");
    return v;
  }

 private:
  std::string file_;
};

// Refuses profile paths that leave the session folder: absolute paths, '..' components, and
// links that resolve outside it.
fs::path ResolveProfilePath(const fs::path& folder, const std::string& relative,
                            const JsonReader& reader, const std::string& field) {
  if (relative.empty()) reader.Fail(field, "expected a non-empty relative path");
  if (relative.find('\0') != std::string::npos) reader.Fail(field, "path contains a NUL byte");
  const fs::path rel(relative);
  if (rel.is_absolute() || rel.has_root_name() || rel.has_root_directory()) {
    reader.Fail(field, "'" + Excerpt(relative) +
                           "' is absolute; expected a path relative to the session folder");
  }
  for (const auto& part : rel) {
    if (part == "..") {
      reader.Fail(field, "'" + Excerpt(relative) + "' leaves the session folder ('..')");
    }
  }
  const fs::path full = folder / rel;
  std::error_code ec;
  if (!fs::exists(full, ec)) {
    if (fs::is_symlink(fs::symlink_status(full, ec))) {
      reader.Fail(field, "'" + Excerpt(relative) + "' is a broken link or a link loop");
    }
    reader.Fail(field, "file '" + Excerpt(relative) + "' not found");
  }
  const fs::path real_folder = fs::canonical(folder, ec);
  const fs::path real_file = fs::canonical(full, ec);
  if (ec) reader.Fail(field, "cannot resolve '" + Excerpt(relative) + "': " + ec.message());
  auto mismatch =
      std::mismatch(real_folder.begin(), real_folder.end(), real_file.begin(), real_file.end());
  if (mismatch.first != real_folder.end()) {
    reader.Fail(field, "'" + Excerpt(relative) + "' is a link that leaves the session folder");
  }
  if (!fs::is_regular_file(real_file, ec)) {
    reader.Fail(field, "'" + Excerpt(relative) + "' is not a regular file");
  }
  return full;
}

}  // namespace

std::string FormatByteLimit(std::uintmax_t bytes) {
  if (bytes < (1u << 20)) return std::to_string(bytes) + " bytes";
  return FormatDouble(static_cast<double>(bytes) / (1u << 20)) + " MiB";
}

void CheckUtf8Text(const std::string& text, const std::string& name) {
  auto starts = [&](const char* prefix, size_t n) {
    return text.size() >= n && text.compare(0, n, prefix, n) == 0;
  };
  if (starts("\x00\x00\xFE\xFF", 4) || starts("\xFF\xFE\x00\x00", 4)) {
    throw InputError(name + ":1: UTF-32 text (byte order mark); expected UTF-8: save it as UTF-8");
  }
  if (starts("\xFF\xFE", 2) || starts("\xFE\xFF", 2)) {
    throw InputError(name + ":1: UTF-16 text (byte order mark); expected UTF-8: save it as UTF-8");
  }
  int line = 1;
  size_t line_start = 0;
  auto fail = [&](size_t i, const std::string& what, const std::string& then) {
    throw InputError(name + ":" + std::to_string(line) + ": " + what + " at column " +
                     std::to_string(i - line_start + 1) + "); " + then);
  };
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      line_start = ++i;
      continue;
    }
    if (c == 0) fail(i, "binary data or UTF-16 text (a NUL byte", "expected UTF-8 text");
    if (c < 0x80) {
      ++i;
      continue;
    }
    size_t n = 0;
    std::uint32_t cp = 0;
    if (c >= 0xC2 && c <= 0xDF) {
      n = 1, cp = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 2, cp = c & 0x0F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 3, cp = c & 0x07;
    }
    bool ok = n > 0;
    for (size_t k = 1; ok && k <= n; ++k) {
      if (i + k >= text.size()) {
        ok = false;
        break;
      }
      const unsigned char d = static_cast<unsigned char>(text[i + k]);
      ok = (d & 0xC0) == 0x80;
      cp = (cp << 6) | (d & 0x3F);
    }
    ok = ok && !(n == 2 && cp < 0x800) && !(n == 3 && cp < 0x10000) && cp <= 0x10FFFF &&
         !(cp >= 0xD800 && cp <= 0xDFFF);
    if (!ok) {
      char hex[8];
      std::snprintf(hex, sizeof(hex), "0x%02X", c);
      fail(i, std::string("not UTF-8 (byte ") + hex, "save the file as UTF-8");
    }
    i += n + 1;
  }
}

bool CheckPoseRange(PoseConvention convention, const std::vector<double>& values,
                    double length_to_mm, std::string* error) {
  constexpr double kMaxTranslationMm = 1e7;  // 10 km.
  constexpr double kMaxAngleDeg = 1e4;
  const std::vector<std::string> names = PoseValueNames(convention);
  const std::vector<std::string> units = PoseValueUnits(convention, "mm");
  for (size_t k = 0; k < values.size() && k < names.size(); ++k) {
    const double v = values[k];
    const bool translation = units[k] == "mm";
    if (translation && !(std::abs(v * length_to_mm) <= kMaxTranslationMm)) {
      if (error) *error = "translation out of range (|value| <= 10 km expected)";
      return false;
    }
    const bool degrees = units[k] == "deg", radians = units[k] == "rad";
    const double limit = radians ? kMaxAngleDeg * 3.14159265358979323846 / 180.0 : kMaxAngleDeg;
    if ((degrees || radians) && !(std::abs(v) <= limit)) {
      if (error) {
        *error = "angle " + names[k] + " out of range (|" + names[k] +
                 "| <= " + FormatDouble(std::round(limit)) + " " + units[k] + " expected)";
      }
      return false;
    }
  }
  return true;
}

std::string FormatDouble(double value) {
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return ec == std::errc() ? std::string(buffer, ptr) : std::string("nan");
}

std::string ReadFileLimited(const fs::path& path, std::uintmax_t max_bytes,
                            const std::string& limit_flag) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) {
    throw InputError(path.string() + ": not found or not a regular file");
  }
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path.string() + ": cannot read: " + ec.message());
  if (size > max_bytes) {
    throw InputError(path.string() + ": " + std::to_string(size) + " bytes exceeds the limit of " +
                     FormatByteLimit(max_bytes) +
                     (limit_flag.empty() ? std::string() : " (raise it with " + limit_flag + ")"));
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    throw InputError(path.string() + ": cannot be read (" +
                     (error == EACCES ? std::string("permission denied")
                      : error != 0    ? std::string(std::strerror(error))
                                      : std::string("cannot open it")) +
                     ")");
  }
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    throw InputError(path.string() + ": read error");
  }
  return text;
}

void ParseProfileCsv(const std::string& text, const std::string& display_name,
                     const std::array<int, 2>& axes, double length_to_mm, std::size_t max_points,
                     Sample* sample) {
  sample->profile.clear();
  sample->skipped_points = 0;
  CheckUtf8Text(text, display_name);
  const std::string expected_header = AxisName(axes[0]) + "," + AxisName(axes[1]);
  size_t pos = 0;
  int line_number = 0;
  bool have_header = false;
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) pos = 3;  // UTF-8 byte order mark.
  const std::string_view all(text);
  while (pos < all.size()) {
    // Lines end with LF, CR LF or a lone CR (old Mac editors and some sensor tools).
    size_t end = pos;
    while (end < all.size() && all[end] != '\n' && all[end] != '\r') ++end;
    const std::string_view line = all.substr(pos, end - pos);
    pos = end + (all.compare(end, 2, "\r\n") == 0 ? 2 : 1);
    ++line_number;
    const std::string_view trimmed = TrimView(line);
    if (trimmed.empty() || trimmed[0] == '#') continue;
    const size_t comma = trimmed.find(',');
    const bool two_fields =
        comma != std::string_view::npos && trimmed.find(',', comma + 1) == std::string_view::npos;
    if (!have_header) {
      std::string header = Lower(std::string(trimmed));
      header.erase(std::remove_if(header.begin(), header.end(),
                                  [](unsigned char c) { return std::isspace(c); }),
                   header.end());
      if (header != expected_header) {
        throw InputError(display_name + ":" + std::to_string(line_number) + ": header '" +
                         Excerpt(std::string(trimmed)) +
                         "' does not match profile_axes; expected '" + expected_header + "'");
      }
      have_header = true;
      continue;
    }
    if (!two_fields) {
      throw InputError(display_name + ":" + std::to_string(line_number) +
                       ": expected 2 comma-separated values (" + expected_header + "), got '" +
                       Excerpt(std::string(trimmed)) + "'");
    }
    const std::string_view fields[2] = {TrimView(trimmed.substr(0, comma)),
                                        TrimView(trimmed.substr(comma + 1))};
    double v[2];
    bool no_return = false;
    for (int k = 0; k < 2; ++k) {
      if (IsNoReturn(fields[k])) {
        no_return = true;
        continue;
      }
      if (!ParseNumber(fields[k], &v[k])) {
        throw InputError(display_name + ":" + std::to_string(line_number) + ": column " +
                         AxisName(axes[k]) + ": expected a finite number, empty or nan, got '" +
                         Excerpt(std::string(fields[k])) + "'");
      }
      if (std::abs(v[k]) > 1e7) {
        throw InputError(display_name + ":" + std::to_string(line_number) + ": column " +
                         AxisName(axes[k]) + ": " + Excerpt(std::string(fields[k])) +
                         " is out of range (|value| <= 1e7 expected)");
      }
    }
    if (no_return) {
      ++sample->skipped_points;
      continue;
    }
    if (sample->profile.size() >= max_points) {
      throw InputError(display_name + ":" + std::to_string(line_number) + ": more than " +
                       std::to_string(max_points) +
                       " points, the limit (raise it with --max-points)");
    }
    sample->profile.emplace_back(v[0] * length_to_mm, v[1] * length_to_mm);
  }
  if (!have_header) {
    throw InputError(display_name + ": empty file; expected a header '" + expected_header + "'");
  }
  if (sample->profile.empty()) {
    throw InputError(display_name + ": no points (" +
                     (sample->skipped_points > 0
                          ? "only " + std::to_string(sample->skipped_points) + " no-return lines"
                          : std::string("only the header")) +
                     "); expected the profile's " + expected_header + " points");
  }
}

nlohmann::json ReadJsonFile(const fs::path& json_path, const SessionReadOptions& options) {
  const std::string file = json_path.string();
  const std::string text =
      ReadFileLimited(json_path, options.max_session_json_bytes, "--max-file-mib");
  const JsonReader r(file);
  CheckUtf8Text(text, file);
  if (const size_t at = JsonNestingExceeded(text, options.max_json_depth);
      at != std::string::npos) {
    throw InputError(file + ":" + std::to_string(LineOf(text, at)) + ": nesting deeper than " +
                     std::to_string(options.max_json_depth) +
                     (options.max_json_depth == 1 ? " level" : " levels") +
                     ", the limit (raise it with --max-nesting)");
  }
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    // e.byte is the position of the error; turn it into a line number.
    std::string what = e.what();
    const size_t colon = what.find("syntax error");
    throw InputError(file + ":" + std::to_string(LineOf(text, e.byte)) + ": invalid JSON (" +
                     Printable(colon != std::string::npos ? what.substr(colon) : what) + ")");
  } catch (const json::exception& e) {
    // A number too large for a double ("number overflow parsing '1e400'"): find its line.
    const std::string what = e.what();
    const size_t open = what.find('\''), close = what.rfind('\'');
    size_t at = std::string::npos;
    if (open != std::string::npos && close > open + 1) {
      at = text.find(what.substr(open + 1, close - open - 1));
    }
    throw InputError(
        file + ":" + std::to_string(at == std::string::npos ? 1 : LineOf(text, at)) +
        ": invalid JSON (" +
        (what.find("number overflow") != std::string::npos
             ? "number " + Excerpt(what.substr(open + 1, close - open - 1)) + " is out of range"
             : Printable(what)) +
        ")");
  }
  {
    DuplicateKeyFinder finder;
    json::sax_parse(text, &finder);
    if (!finder.duplicate().empty()) {
      r.Fail(finder.duplicate(), "given twice; each key may appear once in an object");
    }
  }
  return root;
}

// Profiles parsed together (ReadSession): one per thread, so that at most kProfileBatch - 1
// profiles beyond the session's point limit are held before it is checked.
constexpr size_t kProfileBatch = 4;
constexpr size_t kProfileThreads = 4;  // Threads that parse them, at most.

Session ReadSession(const fs::path& folder, const SessionReadOptions& options) {
  const fs::path json_path = folder / "session.json";
  const std::string file = json_path.string();
  const JsonReader r(file);
  const json root = ReadJsonFile(json_path, options);
  if (!root.is_object()) r.Fail("(top level)", "expected a JSON object");

  Session s;
  s.folder = folder;
  s.format = r.String(r.Require(root, "format", "format"), "format");
  if (s.format != "spherecal-session/1") {
    r.Fail("format",
           "'" + Excerpt(s.format) + "' is not supported; expected 'spherecal-session/1'");
  }
  if (auto it = root.find("name"); it != root.end()) s.name = r.String(*it, "name");
  if (auto it = root.find("units"); it != root.end()) {
    s.units = r.String(*it, "units");
    if (s.units != "mm" && s.units != "m") {
      r.Fail("units", "'" + Excerpt(s.units) + "' is not a unit; expected 'mm' or 'm'");
    }
  }
  const json& sphere = r.Require(root, "sphere", "sphere");
  if (!sphere.is_object())
    r.Fail("sphere", std::string("expected an object, got ") + JsonTypeName(sphere));
  const double radius = r.Number(r.Require(sphere, "radius", "sphere.radius"), "sphere.radius");
  if (!(radius > 0.0)) r.Fail("sphere.radius", "expected a positive number");
  s.sphere_radius_mm = radius * s.LengthToMm();
  if (s.sphere_radius_mm > 1e4) r.Fail("sphere.radius", "out of range (expected at most 10 m)");
  if (s.sphere_radius_mm < 1e-3) {
    r.Fail("sphere.radius", "out of range (expected at least 0.001 mm)");
  }

  const std::string convention =
      r.String(r.Require(root, "pose_convention", "pose_convention"), "pose_convention");
  auto parsed = ParsePoseConvention(convention);
  if (!parsed) {
    std::string names;
    for (auto c : AllPoseConventions())
      names += (names.empty() ? "" : ", ") + PoseConventionName(c);
    r.Fail("pose_convention", "'" + Excerpt(convention) + "' is unknown; expected one of " + names);
  }
  s.convention = *parsed;

  if (auto it = root.find("profile_axes"); it != root.end()) {
    if (!it->is_array() || it->size() != 2) {
      r.Fail("profile_axes", "expected two axis names such as [\"y\", \"z\"]");
    }
    for (int k = 0; k < 2; ++k) {
      const std::string field = "profile_axes[" + std::to_string(k) + "]";
      const std::string a = r.String((*it)[k], field);
      if (a != "x" && a != "y" && a != "z") r.Fail(field, "'" + Excerpt(a) + "' is not x, y or z");
      s.profile_axes[k] = a[0] - 'x';
    }
    if (s.profile_axes[0] == s.profile_axes[1]) r.Fail("profile_axes", "the two axes must differ");
  }

  const json& samples = r.Require(root, "samples", "samples");
  if (!samples.is_array())
    r.Fail("samples", std::string("expected an array, got ") + JsonTypeName(samples));
  if (samples.empty()) r.Fail("samples", "expected at least one sample");
  if (samples.size() > options.max_samples) {
    r.Fail("samples", std::to_string(samples.size()) + " samples exceed the limit of " +
                          std::to_string(options.max_samples) + " (raise it with --max-samples)");
  }
  std::set<std::string> ids;
  std::map<std::pair<std::uint64_t, std::uint64_t>, std::string> profile_owner;
  std::size_t total_points = 0;
  // The profiles are read and parsed in batches, each on up to kProfileThreads threads (the
  // sample session's 30: 31 M instructions, a fifth of a whole calibrate), in order: a batch's
  // errors are the first sample's, and the session's point limit is checked after each batch
  // (at most a batch of profiles beyond it is held).
  std::vector<fs::path> pending;  // Profiles of the last samples of s.samples, unparsed.
  const auto parse_pending = [&] {
    const size_t first = s.samples.size() - pending.size();
    const std::vector<std::exception_ptr> errors =
        ParallelFor(pending.size(), kProfileThreads, [&](size_t k) {
          const std::string text =
              ReadFileLimited(pending[k], options.max_profile_bytes, "--max-profile-mib");
          ParseProfileCsv(text, pending[k].string(), s.profile_axes, s.LengthToMm(),
                          options.max_points_per_profile, &s.samples[first + k]);
        });
    for (size_t k = 0; k < pending.size(); ++k) {
      if (errors[k]) std::rethrow_exception(errors[k]);
      total_points += s.samples[first + k].profile.size();
      if (total_points > options.max_total_points) {
        r.Fail("samples[" + std::to_string(first + k) + "].profile",
               "the profiles up to this one hold " + std::to_string(total_points) +
                   " points, more than the limit of " + std::to_string(options.max_total_points) +
                   " for a session (raise it with --max-total-points)");
      }
    }
    pending.clear();
  };
  const size_t count = static_cast<size_t>(PoseValueCount(s.convention));
  for (size_t i = 0; i < samples.size(); ++i) {
    Sample sample;
    fs::path profile;
    try {
      const std::string at = "samples[" + std::to_string(i) + "]";
      const json& js = samples[i];
      if (!js.is_object()) r.Fail(at, std::string("expected an object, got ") + JsonTypeName(js));
      sample.id = r.String(r.Require(js, "id", at + ".id"), at + ".id");
      if (sample.id.empty()) r.Fail(at + ".id", "expected a non-empty id");
      // Ids reach terminals, CSV and file names: a control character (a newline forging an "OK"
      // line, a terminal escape, NUL) is refused.
      auto control = [](const std::string& t) {
        return std::find_if(t.begin(), t.end(), [](char c) {
                 return static_cast<unsigned char>(c) < 0x20 || c == 0x7f;
               }) != t.end();
      };
      if (control(sample.id)) {
        r.Fail(at + ".id", "'" + Excerpt(sample.id) +
                               "' contains a control character (newline, tab, escape, NUL); "
                               "expected printable text");
      }
      if (!ids.insert(sample.id).second) {
        r.Fail(at + ".id",
               "'" + Excerpt(sample.id) + "' is used by an earlier sample; ids must be unique");
      }
      if (auto it = js.find("group"); it != js.end() && !it->is_null()) {
        sample.group = r.String(*it, at + ".group");
        if (control(sample.group)) {
          r.Fail(at + ".group", "'" + Excerpt(sample.group) +
                                    "' contains a control character; expected printable text");
        }
      }
      const json& pose = r.Require(js, "pose", at + ".pose");
      if (!pose.is_array())
        r.Fail(at + ".pose",
               std::string("expected an array of numbers, got ") + JsonTypeName(pose));
      if (pose.size() != count) {
        r.Fail(at + ".pose", "expected " + std::to_string(count) + " numbers for " + convention +
                                 ", got " + std::to_string(pose.size()));
      }
      for (size_t k = 0; k < pose.size(); ++k) {
        sample.pose_values.push_back(r.Number(pose[k], at + ".pose[" + std::to_string(k) + "]"));
      }
      std::string error;
      if (!CheckPoseRange(s.convention, sample.pose_values, s.LengthToMm(), &error) ||
          !PoseFromValues(s.convention, sample.pose_values, s.LengthToMm(),
                          &sample.base_from_flange, &error)) {
        r.Fail(at + ".pose", error);
      }
      sample.profile_path = r.String(r.Require(js, "profile", at + ".profile"), at + ".profile");
      if (auto it = js.find("side"); it != js.end() && !it->is_null()) {
        const std::string side = r.String(*it, at + ".side");
        if (side == "+") {
          sample.side = 1;
        } else if (side == "-") {
          sample.side = -1;
        } else {
          r.Fail(at + ".side", "'" + Excerpt(side) + "' is not a side; expected \"+\" or \"-\"");
        }
      }
      if (auto it = js.find("config"); it != js.end() && !it->is_null()) {
        sample.config = r.String(*it, at + ".config");
      }
      profile = ResolveProfilePath(folder, sample.profile_path, r, at + ".profile");
      {
        // One file, one measurement: the same file under two names or links is caught by its
        // device and inode.
        struct stat st {};
        if (::stat(profile.c_str(), &st) == 0) {
          const auto key = std::make_pair(static_cast<std::uint64_t>(st.st_dev),
                                          static_cast<std::uint64_t>(st.st_ino));
          const auto [it, inserted] = profile_owner.emplace(key, sample.id);
          if (!inserted) {
            r.Fail(at + ".profile",
                   "'" + Excerpt(sample.profile_path) + "' is already the profile of sample '" +
                       Excerpt(it->second) + "'; every sample needs its own measured profile");
          }
        }
      }
    } catch (const InputError&) {
      parse_pending();  // An earlier sample's profile error is the first error.
      throw;
    }
    s.samples.push_back(std::move(sample));
    pending.push_back(profile);
    if (pending.size() == kProfileBatch) parse_pending();
  }
  parse_pending();
  return s;
}

void WriteSessionFiles(const Session& session, const fs::path& folder,
                       const std::vector<std::pair<std::string, std::string>>& extra_files) {
  std::error_code ec;
  {
    const double scale = 1.0 / session.LengthToMm();
    json root = json::object();
    root["format"] = "spherecal-session/1";
    if (!session.name.empty()) root["name"] = session.name;
    root["units"] = session.units;
    root["sphere"] = {{"radius", session.sphere_radius_mm * scale}};
    root["pose_convention"] = PoseConventionName(session.convention);
    root["profile_axes"] = {AxisName(session.profile_axes[0]), AxisName(session.profile_axes[1])};
    json samples = json::array();
    for (const Sample& sample : session.samples) {
      json js = {{"id", sample.id}};
      if (!sample.group.empty()) js["group"] = sample.group;
      js["pose"] = sample.pose_values.empty()
                       ? ValuesFromPose(session.convention, sample.base_from_flange,
                                        session.LengthToMm())
                       : sample.pose_values;  // As read: a session reads back unchanged.
      js["profile"] = sample.profile_path;
      if (sample.side) js["side"] = *sample.side > 0 ? "+" : "-";
      if (!sample.config.empty()) js["config"] = sample.config;
      samples.push_back(js);

      std::string csv = "# sample " + sample.id + ", " + session.units + "\n" +
                        AxisName(session.profile_axes[0]) + "," +
                        AxisName(session.profile_axes[1]) + "\n";
      for (const auto& p : sample.profile) {
        csv += FormatDouble(p[0] * scale) + "," + FormatDouble(p[1] * scale) + "\n";
      }
      const fs::path relative = fs::path(sample.profile_path).lexically_normal();
      if (relative.empty() || relative.is_absolute() || *relative.begin() == "..") {
        throw InputError(folder.string() + ": sample '" + sample.id + "': profile path '" +
                         sample.profile_path + "' is not inside the session folder");
      }
      const fs::path profile = folder / relative;
      fs::create_directories(profile.parent_path(), ec);
      WriteFileAtomically(profile, csv);
    }
    root["samples"] = samples;
    WriteFileAtomically(folder / "session.json", root.dump(2) + "\n");
    for (const auto& [name, content] : extra_files) WriteFileAtomically(folder / name, content);
  }
}

void WriteSession(const Session& session, const fs::path& folder, bool overwrite,
                  const std::vector<std::pair<std::string, std::string>>& extra_files) {
  StagedFolder staged(folder, overwrite, "--out");
  WriteSessionFiles(session, staged.staging(), extra_files);
  staged.Commit();
}

}  // namespace spherecal
