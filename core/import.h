// Bringing a real cell's data in: robot programs or pose lists from the controller, laser
// profiles from the sensor's software, and pairing them into a session (FORMAT.md).
//
// Pose files (the format is chosen by extension, else recognised from the content):
//   .ls            FANUC TP listing: /POS section P[n]{ GP1: UF, UT, CONFIG (KONFIG), X Y Z mm,
//                  W P R deg, E1.. }, ordered by the /MN motion lines (J/L/C/A P[n] ...). Register
//                  comments ([n:any text]) may hold any character. Moves to PR[] are skipped, and
//                  Skip moves and offsets (Offset, Tool_Offset, WKZ_Offset) warned, naming the
//                  line; extended axes E1.. that vary or are not zero are warned with their
//                  range. Joint representation (J1..) is refused. -> fanuc_xyzwpr, mm.
//   .dat           KUKA data list: [DECL] E6POS|POS|FRAME|E3POS name={X,Y,Z,A,B,C,...} (any field
//                  order, S/T kept as config, E1..E6 not), arrays name[i]={...} or
//                  name[i,j]={...}; declaration order (a warning says so). FDAT F<name> gives the
//                  tool/base of X<name>. Skipped with a warning: joint targets (E6AXIS, AXIS),
//                  all-zero placeholders, the tool/base/load tables of $config.dat (TOOL_DATA[],
//                  BASE_DATA[], LOAD_DATA[], ...). -> kuka_xyzabc, mm.
//   .src           KUKA program: its .dat beside it (same stem, extension .dat in any case)
//                  holds the positions; ordered by the program's PTP/LIN/CIRC (also SPTP, SLIN,
//                  SCIRC, SPL) statements, in file order, inside the editor's ;FOLD inline forms
//                  too (the ;FOLD line itself is a comment). CIRC aux, end: both. Targets: a
//                  name of the .dat (array elements too) or an inline {X .., Y .., Z .., A .., B
//                  .., C ..}. Axis-space targets (HOME, XHOME, E6AXIS/AXIS names, {A1 ..}),
//                  system variables ($AXIS_ACT, $POS_ACT), relative motions (*_REL) and
//                  expressions are skipped with a warning; a name that is neither in the .dat nor
//                  inline is an error. -> kuka_xyzabc, mm.
//   .mod .modx .prg .sys
//                  ABB RAPID: CONST|PERS|VAR robtarget name[{n}] := [[x,y,z],[q1..q4],[cf..],
//                  [eax_a..]]; (statements may span lines), ordered by the instructions that take
//                  robtargets: MoveL/MoveJ/MoveC and their DO/AO/GO/Sync forms, Trigg*, Arc*,
//                  Search* (the ToPoint; the SearchPoint is an output), Spot*, Disp*, Paint*,
//                  Cap*, ContactL (C forms: circle point then end point), and any other
//                  instruction whose first or second argument is a declared robtarget or an inline
//                  [[x,y,z],[q..],[cf..],[ext..]]. Inline targets are named *line<N> (then
//                  *line<N>b, ... on the same line). A robtarget named elsewhere (an expression,
//                  a later argument), assigned at run time, or without a value is warned, naming
//                  the instruction and line. -> xyz_quat_wxyz, mm.
//   .script .urscript .txt (with p[...])
//                  Universal Robots: p[x, y, z, rx, ry, rz] literals, named by `name = p[...]`,
//                  ordered by movej/movel/movep/movec calls. A p[...] computed at run time
//                  (p[frame[0], ...]), inside a call, a function's default argument or all zero
//                  (a placeholder) is skipped with a warning naming the line. -> xyz_rotvec, m.
// Programs: positions that no motion uses are left out with a warning naming them. Extended
// axes (FANUC E1.., KUKA E1..E6, ABB eax_a.. other than 9E9) that vary or are not zero over the
// listed poses are warned with their range: the poses are of the arm only. A program's unit is
// the controller's: "they look like metres" (all translations below 5 mm) is said of tables only.
//   .csv (.txt)    A table, separated by , ; tab or spaces (with ; a decimal comma is accepted),
//                  with a header naming the columns (case-insensitive, any order, a unit such as
//                  "x [mm]" or "rz (deg)" allowed):
//                    x y z A B C -> kuka_xyzabc       x y z W P R -> fanuc_xyzwpr
//                    x y z qw qx qy qz, or x y z q1 q2 q3 q4 -> xyz_quat_wxyz
//                    x y z rx ry rz -> xyz_rotvec (radians) or staubli_xyzrxryrz (degrees): say
//                      which with the convention option or with units in the header
//                    m00 .. m33 -> matrix
//                    actual_TCP_pose_0..5 or target_TCP_pose_0..5 (UR RTDE log) -> xyz_rotvec, m
//                  optional: id (or name), config; other columns are ignored (and reported).
//                  Without a header the columns are the convention's numbers in order.
// Lines may end in CRLF; a UTF-8 byte order mark is skipped. Text must be UTF-8 (also in
// comments: convert Windows-1252 files first). Translations beyond 10 km and angles beyond
// 10000 degrees are errors. Every error is an InputError "FILE:LINE: what was expected".
//
// Profile files:
//   .yaml .yml .xml .json: OpenCV FileStorage (.gz files are refused: decompress them
//       first). A node (by default the only one, or the first of profile, scan_line, points,
//       line, data) holding an Nx3 or Nx2 matrix
//       (also N 3-channel elements), a sequence of [x, y, z] sequences or a flat sequence of
//       x, y, z triples. .Nan is a "no return" point. Nesting deeper than max_nesting levels is
//       refused before OpenCV parses the file (its parser recurses).
//   .csv .txt: two or three columns, with or without a header (x, y, z in any order). Empty or
//       nan fields are "no return".
// With three columns the laser-plane normal is the column whose values are constant. A profile
// without any point (only no-return rows) is an error.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/pose.h"
#include "core/session.h"

namespace spherecal {

// ---------------------------------------------------------------------------------------------
// Poses

struct PoseImportOptions {
  // The convention of a CSV's numbers. Required when the header is ambiguous (x y z rx ry rz) or
  // missing; for program formats it must agree with the format's. Default: from the file.
  std::optional<PoseConvention> convention;
  // "mm" or "m"; empty: the file's (programs), m for xyz_rotvec tables, otherwise mm.
  // Programs' units are fixed by the controller, so a contradicting value is an error.
  std::string units;
  std::uintmax_t max_bytes = 64u << 20;  // Largest pose file (--max-file-mib). Default 64 MiB.
};

// One pose as the controller wrote it.
struct ImportedPose {
  std::string name;            // As in the program: "P[12]", "XP3", "pts{2}", "Waypoint_1_p".
  std::optional<int> number;   // The last number in the name (12, 3, 2, 1), or a CSV's row.
  std::vector<double> values;  // In convention order and the file's units, as written.
  PoseConvention convention = PoseConvention::kMatrix;
  std::string units = "mm";  // "mm" or "m".
  // Robot configuration as written: FANUC CONFIG ('N U T, 0, 0, 0'), KUKA "S 6, T 27",
  // ABB confdata "[0,-1,0,0]", a CSV's config column. Empty if none.
  std::string config;
  // The frames the pose is expressed in, where the file says: FANUC "UF 0, UT 1", KUKA
  // "BASE_NO 0, TOOL_NO 1" (from FDAT), ABB "wobj0, tool0" (from the motion). Empty if unknown.
  std::string frame;
  int line = 0;  // 1-based line of the declaration.
  // The file of `line` when it is not PoseFile::path: a KUKA program's positions are declared
  // in the .dat beside its .src. Empty otherwise.
  std::string file;
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  // The pose, translation in mm.
};

// A parsed pose file.
struct PoseFile {
  std::string path;    // As given.
  std::string format;  // "FANUC TP listing", "KUKA .dat", "ABB RAPID", ...
  PoseConvention convention = PoseConvention::kMatrix;
  std::string units = "mm";
  bool units_assumed = false;          // True when the units were neither given nor written.
  std::vector<ImportedPose> declared;  // Every pose, in declaration order.
  // Indices into `declared` in the order the program's motion instructions first visit them;
  // nullopt when the file has no motion instructions.
  std::optional<std::vector<size_t>> motion_order;
  std::vector<std::string> warnings;  // One line each, "FILE:LINE: ..." where a line applies.

  // The poses to pair with profiles: in motion order if there is one, else declaration order.
  std::vector<ImportedPose> Ordered() const;
};

// Reads a pose file (format by extension, else by content). Throws InputError naming the file
// and line on an unknown format, an unreadable number, a missing field, a pose that cannot be
// converted (e.g. a non-unit quaternion), poses in different frames, units that contradict the
// file, or assumed units that look wrong (translations all below 5 "mm" or above 50 "m" in a
// table). For a KUKA .src it also reads the .dat beside it (same stem, extension .dat in any
// case); two such files are an error.
PoseFile ParsePoseFile(const std::filesystem::path& path,
                       const PoseImportOptions& options = PoseImportOptions());

// A file read together with a pose file: the .dat of a KUKA .src.
struct CompanionText {
  std::string text;
  std::string display_name;  // Used in messages.
};

// The same from text; `display_name` (whose extension chooses the format as for a path) is
// used in messages. `companion`: for a KUKA .src, its .dat (without one, only inline targets can
// be read); ignored for other formats.
PoseFile ParsePoseText(const std::string& text, const std::string& display_name,
                       const PoseImportOptions& options = PoseImportOptions(),
                       const std::optional<CompanionText>& companion = std::nullopt);

// ---------------------------------------------------------------------------------------------
// Profiles

struct ProfileReadOptions {
  double length_to_mm = 1.0;  // Millimetres per unit of the profile files. Default 1 (mm).
  std::string key;            // FileStorage node to read; empty: found as described above.
  std::uintmax_t max_bytes = 256u << 20;  // Per file, as ReadSession's limit. Default 256 MiB.
  std::size_t max_points = 1000000;       // Per file, as ReadSession's limit. Default 10^6.
  int max_nesting = 64;  // FileStorage nesting levels, as ReadSession's JSON limit. Default 64.
};

// One profile file's points.
struct ImportedProfile {
  std::string path;
  std::string format;  // "OpenCV YAML node 'profile' (752x3 matrix)", "CSV, 3 columns", ...
  int columns = 0;     // 2 or 3.
  // Sensor axis (0=x, 1=y, 2=z) of each column, from the header (or x, y, z for three columns
  // without one); nullopt for two columns without a header.
  std::optional<std::array<int, 3>> column_axes;
  std::vector<Eigen::Vector3d> rows;  // Column values in mm (column 2 is 0 for two columns).
  int skipped_points = 0;             // "No return" rows.
  // Per column, whether its values are constant (|max - min| <= 1e-9 * largest |value|).
  std::array<bool, 3> constant = {false, false, false};
  // The laser-plane normal found in this file: the sensor axis of its only constant column
  // (three columns), or the axis missing from a two-column header. nullopt if undecided.
  std::optional<int> normal_axis;
};

// Reads one profile file. Throws InputError "FILE:LINE: ..." (or "FILE: ...") on an unknown
// format, unreadable numbers, a wrong column count, or no suitable FileStorage node.
ImportedProfile ReadProfileFile(const std::filesystem::path& path,
                                const ProfileReadOptions& options = ProfileReadOptions());

// The session's profile_axes for a set of profiles: `forced` if given (then a non-constant
// dropped column is a warning), otherwise the common normal of the files that decide one (the
// other two axes in x, y, z order), otherwise y,z for headerless two-column files (a warning).
// Throws InputError naming the first file that disagrees, or when no file decides.
std::array<int, 2> ChooseProfileAxes(const std::vector<ImportedProfile>& profiles,
                                     const std::optional<std::array<int, 2>>& forced,
                                     std::vector<std::string>* warnings);

// A profile's points in the laser plane for `axes` (as Sample::profile), in mm. Throws
// InputError if a two-column header names other axes.
std::vector<Eigen::Vector2d> ProfileInPlane(const ImportedProfile& profile,
                                            const std::array<int, 2>& axes);

// The profile files named by command-line arguments: files, folders (their files with a
// profile extension) and globs (* ? [..] in the file name), in natural order of their paths.
// Throws InputError for an argument that names nothing.
std::vector<std::filesystem::path> ListProfileFiles(const std::vector<std::string>& arguments);

// ---------------------------------------------------------------------------------------------
// Pairing

// Natural order: digit runs compare as numbers, so "p2" < "p10".
bool NaturalLess(const std::string& a, const std::string& b);

// The last run of digits in `text` ("scan_12" -> 12), nullopt if none (or out of int range).
std::optional<int> LastNumber(const std::string& text);

enum class PairBy {
  kOrder,  // The i-th pose with the i-th profile (natural order of the file names).
  kName,   // A pose's number with the profile whose file name ends in that number.
};

struct Pairing {
  std::vector<std::pair<size_t, size_t>> pairs;  // (pose index, profile index), in pose order.
  std::vector<size_t> unpaired_poses;            // kName only: poses no profile names (e.g. home).
  std::vector<std::string> warnings;
};

// Pairs `poses` (from `pose_file`) with `profiles`. Throws InputError on different counts
// (kOrder), on a profile or pose without a number, duplicate numbers, or a profile whose number
// names no pose (kName).
Pairing PairPosesWithProfiles(const std::vector<ImportedPose>& poses, const std::string& pose_file,
                              const std::vector<std::filesystem::path>& profiles, PairBy by);

// A sample id made from a pose name: letters, digits, '_', '-' and '.' kept ("P[12]" -> "P12").
std::string SampleIdFromName(const std::string& name);

}  // namespace spherecal
