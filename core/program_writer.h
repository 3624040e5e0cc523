// Robot programs of planned flange poses (`spherecal plan --format fanuc|kuka|abb|ur|csv`): a
// program in the cell's language that visits the poses in order, stopping exactly at each, and
// that `spherecal import` (ParsePoseFile / ParsePoseText, core/import.h) reads back to the
// printed precision, without warnings.
//
// Every program starts with a comment saying that spherecal plan wrote it and that the
// operator must check reach, collisions, the configuration and the tool/base frames before
// running it. The poses are of the flange in the robot's base (world) frame:
//   fanuc  <NAME>.ls: /MN sets UFRAME_NUM=0, UTOOL_NUM=0, then "J P[n:id] 10% FINE" per pose;
//          /POS P[n:"id"]{ GP1: UF : 0, UT : 0, CONFIG : 'N U T, 0, 0, 0', X Y Z mm, W P R
//          deg }. -> fanuc_xyzwpr, mm.
//   kuka   <name>.src + <name>.dat: the .src sets $TOOL and $BASE to $NULLFRAME (flange, world)
//          and runs "PTP XPn" per pose; the .dat declares POS XPn={X,Y,Z,A,B,C} (S and T
//          omitted: the controller chooses them) with FDAT FPn={TOOL_NO 0,BASE_NO 0,...}.
//          -> kuka_xyzabc, mm.
//   abb    <name>.mod: MODULE <name> with CONST robtarget p_<id>:=[[x,y,z],[q1..q4],
//          [0,0,0,0],[9E+09 x6]]; and PROC main() with ConfJ\Off and "MoveJ p_<id>, v100,
//          fine, tool0\WObj:=wobj0;" per pose. -> xyz_quat_wxyz, mm.
//   ur     <name>.script: def <name>(): sets a zero TCP (the flange), "p_<id> = p[x, y, z, rx,
//          ry, rz]" then "movej(p_<id>, a=0.5, v=0.25)" per pose; end. -> xyz_rotvec, m.
//   csv    <name>.csv: "#" comment lines, a header "id,x [mm],y [mm],z [mm],<angles [unit]>"
//          naming the convention's columns as the CSV importer reads them, one row a pose.
//          -> the csv_convention (any), mm.
// Numbers: translations with 4 decimals in mm (7 in m), angles with 5 decimals in degrees (9 in
// radians), quaternion and matrix entries with 9 decimals.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "core/pose.h"

namespace spherecal {

// One pose of a plan, in the order the robot visits them.
struct PlannedPose {
  std::string id;     // Shown in the program ("01", "g2_03"); any text (made a valid name).
  std::string group;  // Translation group; written in the programs' comments, may be empty.
  Eigen::Isometry3d base_from_flange = Eigen::Isometry3d::Identity();  // Translation in mm.
};

enum class ProgramFormat { kFanuc, kKuka, kAbb, kUr, kCsv };

// Every format, in the order of the --format help (fanuc, kuka, abb, ur, csv).
const std::vector<ProgramFormat>& AllProgramFormats();

// Parses a --format name: "fanuc", "kuka", "abb", "ur", "csv" (in any case); nullopt if
// unknown.
std::optional<ProgramFormat> ParseProgramFormat(std::string_view name);

// The --format name of a format ("fanuc", ...).
std::string ProgramFormatName(ProgramFormat format);

// One file of a program: a file name without a folder ("spherecal_plan.mod") and its text.
struct ProgramFile {
  std::string name;
  std::string text;
};

// The files of the program visiting `poses` in order: one file, except KUKA's .src then .dat.
// `program_name` ("spherecal_plan") names the program (FANUC /PROG, KUKA DEF/DEFDAT, ABB
// MODULE, UR def) and the files' stem; it is made a valid name of the language (characters
// other than letters, digits and '_' become '_', a leading digit gets a "P"/"p" prefix, FANUC's
// is upper case; at most 36 characters for FANUC, 24 for KUKA, 32 otherwise).
// `csv_convention`: the CSV's columns (ignored for the other formats). Text ends lines in "\n";
// write it with WriteFileAtomically or an OutputSet (core/file_output.h). Throws
// std::invalid_argument on an empty plan or a pose that is not finite or beyond the importer's
// range (10 km).
std::vector<ProgramFile> WriteProgram(ProgramFormat format, const std::vector<PlannedPose>& poses,
                                      const std::string& program_name,
                                      PoseConvention csv_convention = PoseConvention::kKukaXyzabc);

// The name each pose has in the program and in `spherecal import`'s ImportedPose::name, in
// order: FANUC "P[1]".., KUKA "XP1".. (the id in a comment), ABB and UR "p_<id>" (a valid
// identifier of at most 32 characters, unique regardless of case; an empty id gives p_<n>),
// CSV the id (unique; an empty one gives pose_<n>; characters that would break the line, such
// as a line break, become '_').
std::vector<std::string> ProgramPoseNames(ProgramFormat format,
                                          const std::vector<PlannedPose>& poses);

// The pose convention `spherecal import` reads the format's program in: fanuc_xyzwpr,
// kuka_xyzabc, xyz_quat_wxyz (ABB), xyz_rotvec (UR), csv_convention (CSV).
PoseConvention ProgramConvention(ProgramFormat format,
                                 PoseConvention csv_convention = PoseConvention::kKukaXyzabc);

// The length unit of the format's translations: "m" for UR, "mm" otherwise.
std::string ProgramUnits(ProgramFormat format);

}  // namespace spherecal
