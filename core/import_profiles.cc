// Profile readers: OpenCV FileStorage (YAML/XML/JSON; its text checked first by
// filestorage_guards.h) and CSV; laser-plane axes; file lists.
#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include <opencv2/core.hpp>

#include "core/error.h"
#include "core/filestorage_guards.h"
#include "core/import.h"
#include "core/import_text.h"
#include "core/session_io.h"

namespace spherecal {
namespace fs = std::filesystem;
using filestorage_guards::CheckFileStorageKeys;
using filestorage_guards::CheckLineEnds;
using filestorage_guards::CheckMatrixHeader;
using filestorage_guards::CheckNoBase64;
using filestorage_guards::CheckXmlAttributeValues;
using filestorage_guards::CheckYamlDocumentStarts;
using filestorage_guards::CountFileStorageValues;
using filestorage_guards::FileStorageNestingExceeded;
using filestorage_guards::JsonNestingExceeded;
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
