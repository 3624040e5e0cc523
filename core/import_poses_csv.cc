// CSV tables of poses (.csv, .tsv, .txt): the header names the convention's columns.
#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "core/import_poses_internal.h"

namespace spherecal::pose_import {
namespace {

struct CsvLayout {
  PoseConvention convention;
  std::vector<std::string> names;  // Lower case, in convention order.
  std::string units;               // Units the layout implies ("m" for RTDE), or empty.
  bool rx_ry_rz = false;           // x y z rx ry rz: UR (radians) or Staubli (degrees).
};

const std::vector<CsvLayout>& CsvLayouts() {
  static const std::vector<CsvLayout> layouts = [] {
    std::vector<CsvLayout> l = {
        {PoseConvention::kKukaXyzabc, {"x", "y", "z", "a", "b", "c"}, "", false},
        {PoseConvention::kFanucXyzwpr, {"x", "y", "z", "w", "p", "r"}, "", false},
        {PoseConvention::kXyzQuatWxyz, {"x", "y", "z", "qw", "qx", "qy", "qz"}, "", false},
        {PoseConvention::kXyzQuatWxyz, {"x", "y", "z", "q1", "q2", "q3", "q4"}, "", false},
        {PoseConvention::kXyzRotvec, {"x", "y", "z", "rx", "ry", "rz"}, "", true},
    };
    CsvLayout matrix{PoseConvention::kMatrix, {}, "", false};
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c)
        matrix.names.push_back("m" + std::to_string(r * 10 + c + 100).substr(1));
    }
    l.push_back(matrix);
    for (const char* prefix : {"actual_tcp_pose_", "target_tcp_pose_"}) {
      CsvLayout rtde{PoseConvention::kXyzRotvec, {}, "m", false};
      for (int k = 0; k < 6; ++k) rtde.names.push_back(prefix + std::to_string(k));
      l.push_back(rtde);
    }
    return l;
  }();
  return layouts;
}

void ParseCsv(const SourceText& src, const PoseImportOptions& options, PoseFile* file,
              PoseCollector* out) {
  int first = 1;
  while (first <= src.LineCount() && import_text::IsCsvCommentOrBlank(src.Line(first))) ++first;
  if (first > src.LineCount()) src.Fail(0, "empty file; expected a header and one pose a line");
  const char sep = import_text::DetectSeparator(src.Line(first));
  const std::vector<std::string> head = import_text::SplitFields(src.Line(first), sep);
  bool header = false;
  for (const std::string& f : head) {
    double v;
    header = header || !import_text::ParseCsvNumber(f, sep, &v);
  }
  std::vector<int> columns;  // Column of each convention number.
  int id_column = -1, config_column = -1;
  std::string header_units;
  if (header) {
    std::map<std::string, int> index;
    std::map<std::string, std::string> units;
    for (size_t k = 0; k < head.size(); ++k) {
      const auto [name, unit] = import_text::CsvColumnName(head[k]);
      if (!index.emplace(name, static_cast<int>(k)).second) {
        src.Fail(first, "column '" + Excerpt(head[k]) + "' appears twice");
      }
      units[name] = unit;
    }
    std::vector<const CsvLayout*> matches;
    for (const CsvLayout& layout : CsvLayouts()) {
      bool all = true;
      for (const std::string& n : layout.names) all = all && index.count(n);
      if (all) matches.push_back(&layout);
    }
    if (matches.size() == 2 && matches[0]->names[0] == "actual_tcp_pose_0" &&
        matches[1]->names[0] == "target_tcp_pose_0") {
      matches.pop_back();  // An RTDE log with both: the measured pose.
      out->Warn(first, "using actual_TCP_pose (the measured pose), not target_TCP_pose");
    }
    if (matches.empty()) {
      src.Fail(first, "header '" + Excerpt(src.Line(first)) +
                          "' names no pose convention's columns; expected e.g. x,y,z,A,B,C "
                          "(kuka_xyzabc), x,y,z,W,P,R (fanuc_xyzwpr), x,y,z,qw,qx,qy,qz, "
                          "x,y,z,rx,ry,rz or m00..m33, and optionally id");
    }
    if (matches.size() > 1) {
      src.Fail(first, "header names the columns of both " +
                          PoseConventionName(matches[0]->convention) + " and " +
                          PoseConventionName(matches[1]->convention) + "; keep one set");
    }
    const CsvLayout& layout = *matches[0];
    PoseConvention convention = layout.convention;
    std::string angle_unit;
    for (size_t k = 3; k < layout.names.size() && convention != PoseConvention::kMatrix; ++k) {
      if (!units[layout.names[k]].empty()) angle_unit = units[layout.names[k]];
    }
    if (layout.rx_ry_rz) {
      if (options.convention == PoseConvention::kStaubliXyzrxryrz ||
          (!options.convention && angle_unit == "deg")) {
        convention = PoseConvention::kStaubliXyzrxryrz;
      } else if (!options.convention && angle_unit != "rad") {
        src.Fail(first,
                 "columns x,y,z,rx,ry,rz are Universal Robots' xyz_rotvec (radians) or "
                 "Staubli's staubli_xyzrxryrz (degrees); give the convention or write "
                 "the unit in the header, e.g. 'rx [rad]'");
      }
    }
    if (options.convention && *options.convention != convention) {
      src.Fail(first, "the header names " + PoseConventionName(convention) +
                          " columns but the convention asked for is " +
                          PoseConventionName(*options.convention));
    }
    const bool radians = convention == PoseConvention::kXyzRotvec;
    if (!angle_unit.empty() && convention != PoseConvention::kMatrix &&
        angle_unit != (radians ? "rad" : "deg")) {
      src.Fail(first, PoseConventionName(convention) + " angles are in " +
                          (radians ? "radians" : "degrees") + ", the header says '" +
                          Excerpt(angle_unit) + "'");
    }
    for (const std::string& n : layout.names) columns.push_back(index[n]);
    for (const char* n : {"x", "y", "z", "m03", "m13", "m23"}) {
      if (!index.count(n) || units[n].empty()) continue;
      if (units[n] != "mm" && units[n] != "m") {
        src.Fail(first,
                 "column " + std::string(n) + ": unit '" + Excerpt(units[n]) + "' is not mm or m");
      }
      if (!header_units.empty() && header_units != units[n]) {
        src.Fail(first, "the columns' units disagree (" + header_units + " and " + units[n] + ")");
      }
      header_units = units[n];
    }
    if (header_units.empty()) header_units = layout.units;
    for (const char* n : {"id", "name", "point", "pose", "label", "target"}) {
      if (id_column < 0 && index.count(n)) id_column = index[n];
    }
    for (const char* n : {"config", "cfg", "configuration"}) {
      if (config_column < 0 && index.count(n)) config_column = index[n];
    }
    std::string ignored;
    int ignored_count = 0;
    for (size_t k = 0; k < head.size(); ++k) {
      const int col = static_cast<int>(k);
      if (col == id_column || col == config_column ||
          std::find(columns.begin(), columns.end(), col) != columns.end()) {
        continue;
      }
      if (++ignored_count <= 6) ignored += (ignored.empty() ? "" : ", ") + Excerpt(head[k]);
    }
    if (ignored_count > 0) {
      out->Warn(
          first,
          "ignored columns: " + ignored +
              (ignored_count > 6 ? " and " + std::to_string(ignored_count - 6) + " more" : ""));
    }
    file->convention = convention;
  } else {
    if (!options.convention) {
      src.Fail(first,
               "no header naming the columns (e.g. id,x,y,z,A,B,C) and no convention "
               "given");
    }
    file->convention = *options.convention;
    const int count = PoseValueCount(file->convention);
    if (static_cast<int>(head.size()) != count) {
      src.Fail(first, "expected " + std::to_string(count) + " numbers for " +
                          PoseConventionName(file->convention) + " (no header), got " +
                          std::to_string(head.size()));
    }
    for (int k = 0; k < count; ++k) columns.push_back(k);
  }
  if (!options.units.empty() && !header_units.empty() && options.units != header_units) {
    src.Fail(first,
             "the header says " + header_units + ", the units asked for are " + options.units);
  }
  file->units = !options.units.empty() ? options.units : header_units;
  if (file->units.empty()) {
    file->units = file->convention == PoseConvention::kXyzRotvec ? "m" : "mm";
    file->units_assumed = true;
  }
  const std::vector<std::string> names = PoseValueNames(file->convention);
  int row = 0;
  for (int l = header ? first + 1 : first; l <= src.LineCount(); ++l) {
    if (import_text::IsCsvCommentOrBlank(src.Line(l))) continue;
    std::vector<std::string> fields = import_text::SplitFields(src.Line(l), sep);
    while (fields.size() > head.size() && fields.back().empty()) fields.pop_back();
    if (fields.size() != head.size()) {
      src.Fail(l, "expected " + std::to_string(head.size()) + " fields" +
                      (header ? " (as the header)" : "") + ", got " +
                      std::to_string(fields.size()));
    }
    ImportedPose pose;
    pose.line = l;
    ++row;
    for (size_t k = 0; k < columns.size(); ++k) {
      double v = 0.0;
      if (!import_text::ParseCsvNumber(fields[columns[k]], sep, &v)) {
        src.Fail(l, "column " + (header ? Excerpt(head[columns[k]]) : names[k]) +
                        ": expected a number, got '" + Excerpt(fields[columns[k]]) + "'");
      }
      pose.values.push_back(v);
    }
    if (id_column >= 0 && !fields[id_column].empty()) {
      pose.name = fields[id_column];
    } else {
      pose.name = "pose_" + std::to_string(row);
      pose.number = row;
    }
    if (config_column >= 0) pose.config = fields[config_column];
    out->Add(std::move(pose));
  }
}

}  // namespace

PoseFormat CsvFormat() {
  PoseFormat f;
  f.name = "CSV table";
  f.extensions = {".csv", ".txt", ".tsv"};
  f.case_sensitive_names = true;
  f.table = true;
  f.parse = [](const ParseContext& c) { ParseCsv(c.src, c.options, c.file, c.out); };
  return f;
}

}  // namespace spherecal::pose_import
