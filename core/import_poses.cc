// Pose files: the format registry, recognising a file's format, and the checks common to every
// format. The parsers are one file a format: core/import_poses_{fanuc,kuka,rapid,ur,csv}.cc.
//
// Adding a format: one file core/import_poses_<name>.cc defining a PoseFormat (its factory
// declared in import_poses_internal.h), and one line in PoseFormats(); the file goes into
// core/CMakeLists.txt's sources.
#include <algorithm>
#include <cctype>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"
#include "core/import.h"
#include "core/import_poses_internal.h"
#include "core/import_text.h"
#include "core/session_io.h"

namespace spherecal {
namespace pose_import {

const std::vector<PoseFormat>& PoseFormats() {
  // When no extension decides, the content is recognised in this order (PoseFormat::sniff).
  static const std::vector<PoseFormat> formats = {
      FanucFormat(),        // .ls
      RapidFormat(),        // .mod .modx .prg .sys
      KukaDataFormat(),     // .dat
      KukaProgramFormat(),  // .src
      UrFormat(),           // .script .urscript (and a .txt or .csv with p[...])
      CsvFormat(),          // .csv .txt .tsv
  };
  return formats;
}

// ----------------------------------------------------------------------- shared by the parsers

// "a, b, c" of at most `cap` names, then " and K more".
std::string NameList(const std::vector<std::string>& names, size_t cap) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < cap; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > cap) s += " and " + std::to_string(names.size() - cap) + " more";
  return s;
}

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

ValueList ParseValueList(TokenCursor* c, const std::string& what, int depth) {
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

std::string Upper(std::string_view text) {
  std::string s(text);
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
  return s;
}

std::string TokensText(const std::vector<Token>& tokens, Range r) {
  std::string s;
  for (size_t i = r.begin; i < r.end; ++i) s += tokens[i].text;
  return s;
}

bool AllZero(const std::vector<double>& values) {
  return std::all_of(values.begin(), values.end(), [](double v) { return v == 0.0; });
}

// Warns of extended axes (an integrated rail E1, ...) that vary or are not zero over the listed
// poses: the poses are of the arm on its carriage.
void WarnExtendedAxes(const SourceText& src, const ExtendedAxes& extended, PoseCollector* out) {
  const PoseFile& file = out->file();
  std::vector<size_t> listed;
  if (file.motion_order) {
    listed = *file.motion_order;
  } else {
    for (size_t i = 0; i < file.declared.size(); ++i) listed.push_back(i);
  }
  for (const auto& [axis, e] : extended) {
    std::map<size_t, double> value_of(e.values.begin(), e.values.end());
    std::vector<size_t> carrying;
    double low = 0.0, high = 0.0;
    for (size_t i : listed) {
      auto it = value_of.find(i);
      if (it == value_of.end()) continue;
      low = carrying.empty() ? it->second : std::min(low, it->second);
      high = carrying.empty() ? it->second : std::max(high, it->second);
      carrying.push_back(i);
    }
    if (carrying.empty() || (low == 0.0 && high == 0.0)) continue;
    const ImportedPose& first = file.declared[carrying.front()];
    const ImportedPose& last = file.declared[carrying.back()];
    const std::string unit = e.unit.empty() ? "" : " " + e.unit;
    const bool rail = Lower(e.unit) == "mm";
    out->Warn(
        src, first.line,
        (carrying.size() == 1 ? first.name + " carries"
                              : first.name + " to " + last.name + " carry") +
            " an extended axis " + axis +
            (low == high ? " of " + FormatDouble(low) + unit
                         : " from " + FormatDouble(low) + " to " + FormatDouble(high) + unit) +
            "; the poses are of the arm only unless the " + (rail ? "rail" : "extended axis") +
            " is integrated into the world frame");
  }
}

}  // namespace pose_import

namespace fs = std::filesystem;
using import_text::Excerpt;
using import_text::Lower;
using import_text::SourceText;
using pose_import::PoseFormat;
using pose_import::PoseFormats;

namespace {

bool HasExtension(const std::vector<std::string>& extensions, const std::string& ext) {
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

// The format of a file: by its extension (unless a format claiming the extension recognises the
// content), else by its content, in registry order.
const PoseFormat& DetectFormat(const SourceText& src) {
  const std::string ext = Lower(fs::path(src.name()).extension().string());
  const std::string& text = src.text();
  std::optional<std::string> upper;  // The first MiB in upper case, made when first needed.
  auto sniff = [&](const PoseFormat& f) {
    if (!f.sniff) return false;
    if (!upper) upper = pose_import::Upper(text.substr(0, 1 << 20));
    return f.sniff(*upper, text);
  };
  for (const PoseFormat& owner : PoseFormats()) {
    if (!HasExtension(owner.extensions, ext)) continue;
    for (const PoseFormat& f : PoseFormats()) {
      if (HasExtension(f.claimed_extensions, ext) && sniff(f)) return f;
    }
    return owner;
  }
  for (const PoseFormat& f : PoseFormats()) {
    if (sniff(f)) return f;
  }
  src.Fail(0, "unknown pose file format '" + Excerpt(ext) +
                  "': expected a FANUC .ls, KUKA .src/.dat, ABB .mod/.prg, Universal Robots "
                  ".script/.txt or a .csv table");
}

// Checks that apply to every format once the poses are read.
void FinishFile(const SourceText& src, const PoseFormat& format, PoseFile* file) {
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
      const std::string where =
          p.file.empty() ? src.Where(p.line) : p.file + ":" + std::to_string(p.line);
      throw InputError(where + ": " + p.name + " is in '" + p.frame + "' but " + framed->name +
                       " (line " + std::to_string(framed->line) + ") is in '" + framed->frame +
                       "'; all poses must share one user/base frame and one tool");
    }
  }
  const std::string consequence =
      ": the result is that tool's pose of the sensor (zero the tool or re-record with the "
      "flange tool if you need flange_from_sensor)";
  if (framed) {
    const std::string& f = framed->frame;
    if (format.flange_frame && !format.flange_frame(f)) {
      file->warnings.push_back(src.name() + ": the poses are of the tool in '" + f +
                               "', not of the flange" + consequence);
    }
  } else if (format.unnamed_tool) {
    file->warnings.push_back(src.name() + ": " + format.unnamed_tool + consequence);
  }
  // Units that look wrong: no robot flange stays within 5 mm of the base origin (said of tables
  // only: a program's unit is the controller's, and its small values are placeholders or local
  // frames), and none reaches 50 m.
  double largest = 0.0;
  for (const ImportedPose& p : file->declared) {
    largest = std::max(largest, p.transform.translation().cwiseAbs().maxCoeff() /
                                    (file->units == "m" ? 1000.0 : 1.0));
  }
  const bool doubtful = (format.table && file->units == "mm" && largest < 5.0) ||
                        (file->units == "m" && largest > 50.0);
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

namespace {

// Refuses binary data, naming its line (and for a .tp the ASCII listing to print).
void CheckText(const std::string& text, const std::string& display_name) {
  const size_t nul = text.find('\0');
  if (nul == std::string::npos) return;
  const bool tp = Lower(fs::path(display_name).extension().string()) == ".tp";
  const size_t line_start = text.rfind('\n', nul);
  throw InputError(
      display_name + ":" +
      std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(nul), '\n')) +
      ": binary data (a NUL byte at column " +
      std::to_string(line_start == std::string::npos ? nul + 1 : nul - line_start) +
      "); expected a text file" +
      (tp ? " (a FANUC .tp program is binary: print it as an ASCII .ls listing)" : std::string()));
}

// The companion beside a program (a KUKA .src's .dat): same stem, `extension` in any case;
// nullopt if none.
std::optional<fs::path> CompanionBeside(const fs::path& program, const std::string& extension) {
  const fs::path dir = program.parent_path();
  std::vector<fs::path> found;
  std::error_code ec;
  for (fs::directory_iterator it(dir.empty() ? fs::path(".") : dir, ec), end; !ec && it != end;
       it.increment(ec)) {
    const fs::path name = it->path().filename();
    std::error_code status_ec;
    if (name.stem() == program.stem() && Lower(name.extension().string()) == extension &&
        fs::is_regular_file(it->path(), status_ec)) {
      found.push_back(dir / name);
    }
  }
  std::sort(found.begin(), found.end());
  if (found.size() > 1) {
    throw InputError(program.string() + ": both " + found[0].string() + " and " +
                     found[1].string() + " are beside it; keep the program's one " + extension);
  }
  if (found.empty()) return std::nullopt;
  return found[0];
}

}  // namespace

PoseFile ParsePoseText(const std::string& text, const std::string& display_name,
                       const PoseImportOptions& options,
                       const std::optional<CompanionText>& companion) {
  CheckText(text, display_name);
  if (!options.units.empty() && options.units != "mm" && options.units != "m") {
    throw InputError(display_name + ": units '" + Excerpt(options.units) + "': expected mm or m");
  }
  const SourceText src(display_name, text);
  PoseFile file;
  file.path = display_name;
  const PoseFormat& format = DetectFormat(src);
  file.format = format.name;
  if (format.convention) {
    file.convention = *format.convention;
    if (options.convention && *options.convention != *format.convention) {
      src.Fail(0, std::string("a ") + format.name + " holds " +
                      PoseConventionName(*format.convention) + " poses, not " +
                      PoseConventionName(*options.convention));
    }
  }
  if (format.units) {
    file.units = format.units;
    if (!options.units.empty() && options.units != format.units) {
      src.Fail(0, std::string("a ") + format.name + "'s positions are in " + format.units +
                      ", not " + options.units);
    }
  }
  std::optional<SourceText> data;
  if (format.companion_extension && companion) {
    CheckText(companion->text, companion->display_name);
    data.emplace(companion->display_name, companion->text);
  }
  pose_import::PoseCollector collector(src, &file, format.case_sensitive_names);
  format.parse({src, data ? &*data : nullptr, options, &file, &collector});
  FinishFile(src, format, &file);
  return file;
}

PoseFile ParsePoseFile(const fs::path& path, const PoseImportOptions& options) {
  const std::string text = ReadFileLimited(path, options.max_bytes, "--max-file-mib");
  std::optional<CompanionText> companion;
  const std::string ext = Lower(path.extension().string());
  for (const PoseFormat& f : PoseFormats()) {
    if (!f.companion_extension || !HasExtension(f.extensions, ext)) continue;
    if (const std::optional<fs::path> beside = CompanionBeside(path, f.companion_extension)) {
      companion = CompanionText{ReadFileLimited(*beside, options.max_bytes, "--max-file-mib"),
                                beside->string()};
    }
  }
  return ParsePoseText(text, path.string(), options, companion);
}

}  // namespace spherecal
