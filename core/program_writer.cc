// Robot programs of planned flange poses; the formats are described in program_writer.h and
// read back by core/import_poses_{fanuc,kuka,rapid,ur,csv}.cc.
#include "core/program_writer.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace spherecal {
namespace {

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool IsIdentChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// `value` with `decimals` decimals, never "-0.0000".
std::string Fixed(double value, int decimals) {
  char buffer[64];
  const auto [ptr, ec] =
      std::to_chars(buffer, buffer + sizeof(buffer), value, std::chars_format::fixed, decimals);
  std::string s = ec == std::errc() ? std::string(buffer, ptr) : std::string("nan");
  if (s[0] == '-' && s.find_first_not_of("-0.") == std::string::npos) s.erase(0, 1);
  return s;
}

// Decimals of a number in `unit` (PoseValueUnits): 0.1 µm, 1e-5 degree, 1e-9 otherwise.
int Decimals(const std::string& unit) {
  if (unit == "mm") return 4;
  if (unit == "m") return 7;
  if (unit == "deg") return 5;
  return 9;
}

// The pose's numbers in `convention`, formatted, translations in `units`.
std::vector<std::string> Numbers(PoseConvention convention, const PlannedPose& pose,
                                 const std::string& units) {
  const std::vector<double> values =
      ValuesFromPose(convention, pose.base_from_flange, units == "m" ? 1000.0 : 1.0);
  const std::vector<std::string> value_units = PoseValueUnits(convention, units);
  std::vector<std::string> out;
  for (size_t k = 0; k < values.size(); ++k)
    out.push_back(Fixed(values[k], Decimals(value_units[k])));
  return out;
}

// Printable ASCII for a comment: other bytes (line breaks, UTF-8) and `banned` become '_'.
std::string CommentText(const std::string& text, const std::string& banned = "") {
  std::string s;
  for (char c : text) {
    const bool printable =
        static_cast<unsigned char>(c) >= 0x20 && static_cast<unsigned char>(c) < 0x7f;
    s += printable && banned.find(c) == std::string::npos ? c : '_';
  }
  return s;
}

// `text` as an identifier: letters, digits and '_' (others become '_'), starting with a letter
// (else `prefix` is put first), at most `max_length` characters.
std::string Identifier(const std::string& text, const std::string& prefix, size_t max_length) {
  std::string s;
  for (char c : text) s += IsIdentChar(c) && static_cast<unsigned char>(c) < 0x80 ? c : '_';
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) s = prefix + s;
  return s.substr(0, max_length);
}

// `base` made unique in `used` (compared in lower case unless `case_sensitive`) by a suffix
// _2, _3, ... within `max_length` characters; the name is added to `used`.
std::string Unique(const std::string& base, size_t max_length, bool case_sensitive,
                   std::set<std::string>* used) {
  auto key = [&](const std::string& s) { return case_sensitive ? s : Lower(s); };
  std::string name = base;
  for (int k = 2; used->count(key(name)); ++k) {
    const std::string suffix = "_" + std::to_string(k);
    name = base.substr(0, max_length - suffix.size()) + suffix;
  }
  used->insert(key(name));
  return name;
}

constexpr size_t kIdentifierLength = 32;  // RAPID's limit; also used for UR.

// The program's name in `format`'s language (see WriteProgram).
std::string ProgramIdentifier(ProgramFormat format, const std::string& program_name) {
  switch (format) {
    case ProgramFormat::kFanuc: {
      std::string s = Identifier(program_name, "P", 36);
      for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
      return s;
    }
    case ProgramFormat::kKuka:
      return Identifier(program_name, "p", 24);
    case ProgramFormat::kAbb: {
      const std::string s = Identifier(program_name, "p", kIdentifierLength);
      return Lower(s) == "main" ? "main_module" : s;  // PROC main() is in the module.
    }
    case ProgramFormat::kUr:
    case ProgramFormat::kCsv:
      return Identifier(program_name, "p", kIdentifierLength);
  }
  return program_name;
}

std::string GroupNote(const PlannedPose& pose) {
  return pose.group.empty() ? "" : " (group " + CommentText(pose.group) + ")";
}

// `text` broken at spaces into lines of at most `width` characters (longer words stay whole).
std::vector<std::string> Wrap(const std::string& text, size_t width) {
  std::vector<std::string> out;
  std::string line;
  for (size_t i = 0; i < text.size();) {
    size_t end = text.find(' ', i);
    if (end == std::string::npos) end = text.size();
    const std::string word = text.substr(i, end - i);
    i = end + 1;
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) out.push_back(line);
  return out;
}

// The header comment, without the comment marker, in lines of at most `width` characters.
std::vector<std::string> Header(ProgramFormat format, size_t count, size_t width = 90) {
  std::string frames, configuration;
  switch (format) {
    case ProgramFormat::kFanuc:
      frames = "UT 0 (UTOOL_NUM=0, the flange) in UF 0 (UFRAME_NUM=0, world)";
      configuration = "CONFIG N U T, 0, 0, 0 is a placeholder: set each configuration";
      break;
    case ProgramFormat::kKuka:
      frames = "TOOL 0 ($TOOL = $NULLFRAME, the flange) in BASE 0 ($BASE = $NULLFRAME, world)";
      configuration =
          "S and T are not given: the controller chooses them (a BCO run may need a PTP to a "
          "known axis position first)";
      break;
    case ProgramFormat::kAbb:
      frames = "tool0 (the flange) in wobj0 (world)";
      configuration =
          "confdata [0,0,0,0] is a placeholder: ConfJ\\Off lets MoveJ take the configuration "
          "nearest the current one";
      break;
    case ProgramFormat::kUr:
      frames = "a zero TCP (the flange) in the robot base frame";
      configuration = "movej takes the inverse kinematics solution nearest the current joints";
      break;
    case ProgramFormat::kCsv:
      frames = "the flange (tool 0, TCP zero) in the robot base frame (base/user frame 0)";
      break;
  }
  std::vector<std::string> paragraphs = {
      "Written by spherecal plan: " + std::to_string(count) +
          " flange poses for the hand-eye calibration, visited in order.",
      "BEFORE RUNNING IT the operator must check reach, collisions (sensor, cables, fixtures), "
      "the configuration and the tool/base frames, first at reduced speed.",
      "The poses are of " + frames + ".",
  };
  if (!configuration.empty()) paragraphs.push_back(configuration + ".");
  paragraphs.push_back(
      "Record one profile at each pose (the robot stops exactly there); spherecal import reads "
      "the poses back from this file.");
  std::vector<std::string> lines;
  for (const std::string& p : paragraphs) {
    for (std::string& l : Wrap(p, width)) lines.push_back(std::move(l));
  }
  return lines;
}

std::vector<ProgramFile> WriteFanuc(const std::vector<PlannedPose>& poses,
                                    const std::string& name) {
  // Remarks are at most 32 characters on a teach pendant; ';' would end the statement.
  std::vector<std::string> mn;
  for (const std::string& l : Header(ProgramFormat::kFanuc, poses.size(), 30)) {
    mn.push_back("!" + CommentText(l, ";\"'"));
  }
  mn.push_back("UFRAME_NUM=0");
  mn.push_back("UTOOL_NUM=0");
  std::vector<std::string> comments;
  for (size_t i = 0; i < poses.size(); ++i) {
    // Position comments are at most 16 characters, up to the closing ']'.
    comments.push_back(CommentText(poses[i].id, "\"'[]:;").substr(0, 16));
    const std::string p =
        "P[" + std::to_string(i + 1) + (comments[i].empty() ? "" : ":" + comments[i]) + "]";
    mn.push_back("J " + p + " 10% FINE");
  }
  std::string text = "/PROG  " + name + "\n/ATTR\n";
  text +=
      "OWNER\t\t= MNEDITOR;\nCOMMENT\t\t= \"spherecal plan\";\nPROG_SIZE\t= 0;\nFILE_NAME\t= ;\n"
      "VERSION\t\t= 0;\nLINE_COUNT\t= " +
      std::to_string(mn.size()) +
      ";\nMEMORY_SIZE\t= 0;\nPROTECT\t\t= READ_WRITE;\n"
      "TCD:  STACK_SIZE\t= 0,\n      TASK_PRIORITY\t= 50,\n      TIME_SLICE\t= 0,\n"
      "      BUSY_LAMP_OFF\t= 0,\n      ABORT_REQUEST\t= 0,\n      PAUSE_REQUEST\t= 0;\n"
      "DEFAULT_GROUP\t= 1,*,*,*,*;\nCONTROL_CODE\t= 00000000 00000000;\n/MN\n";
  for (size_t k = 0; k < mn.size(); ++k) {
    std::string number = std::to_string(k + 1);
    number.insert(0, number.size() < 4 ? 4 - number.size() : 0, ' ');
    // Motion lines have the type right after the ':', others two spaces.
    text += number + (mn[k][0] == 'J' ? ":" : ":  ") + mn[k] + " ;\n";
  }
  text += "/POS\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::vector<std::string> v = Numbers(PoseConvention::kFanucXyzwpr, poses[i], "mm");
    text += "P[" + std::to_string(i + 1) + (comments[i].empty() ? "" : ":\"" + comments[i] + "\"") +
            "]{\n   GP1:\n\tUF : 0, UT : 0,\t\tCONFIG : 'N U T, 0, 0, 0',\n\tX = " + v[0] +
            "  mm,\tY = " + v[1] + "  mm,\tZ = " + v[2] + "  mm,\n\tW = " + v[3] +
            " deg,\tP = " + v[4] + " deg,\tR = " + v[5] + " deg\n};\n";
  }
  text += "/END\n";
  return {{name + ".ls", text}};
}

std::vector<ProgramFile> WriteKuka(const std::vector<PlannedPose>& poses, const std::string& name) {
  std::string src = "&ACCESS RVP\n&REL 1\nDEF " + name + "( )\n";
  for (const std::string& l : Header(ProgramFormat::kKuka, poses.size())) src += "; " + l + "\n";
  src +=
      ";FOLD INI\n  BAS (#INITMOV,0 )\n;ENDFOLD (INI)\n"
      "$TOOL = $NULLFRAME ; TOOL 0: the flange\n"
      "$BASE = $NULLFRAME ; BASE 0: world\n"
      "$IPO_MODE = #BASE\n"
      "BAS (#VEL_PTP,10 )\n"
      "; PTP HOME ; a move to a known axis position, if the controller needs one first\n";
  std::string dat = "&ACCESS RVP\n&REL 1\nDEFDAT " + name + "\n";
  dat += "; The poses of " + name +
         ".src, written by spherecal plan: of the flange (TOOL_NO 0) in world (BASE_NO 0).\n"
         "; Check them as the .src says before running it.\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::string n = std::to_string(i + 1);
    const std::string comment = " ; " + CommentText(poses[i].id) + GroupNote(poses[i]);
    const std::vector<std::string> v = Numbers(PoseConvention::kKukaXyzabc, poses[i], "mm");
    src += "PTP XP" + n + comment + "\n";
    dat += "DECL POS XP" + n + "={X " + v[0] + ",Y " + v[1] + ",Z " + v[2] + ",A " + v[3] + ",B " +
           v[4] + ",C " + v[5] + "}" + comment + "\n";
    dat += "DECL FDAT FP" + n + "={TOOL_NO 0,BASE_NO 0,IPO_FRAME #BASE}\n";
  }
  src += "END\n";
  dat += "ENDDAT\n";
  return {{name + ".src", src}, {name + ".dat", dat}};
}

std::vector<ProgramFile> WriteAbb(const std::vector<PlannedPose>& poses, const std::string& name) {
  const std::vector<std::string> names = ProgramPoseNames(ProgramFormat::kAbb, poses);
  std::string text = "MODULE " + name + "\n";
  for (const std::string& l : Header(ProgramFormat::kAbb, poses.size())) text += "  ! " + l + "\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::vector<std::string> v = Numbers(PoseConvention::kXyzQuatWxyz, poses[i], "mm");
    text += "  ! " + CommentText(poses[i].id) + GroupNote(poses[i]) + "\n";
    text += "  CONST robtarget " + names[i] + ":=[[" + v[0] + "," + v[1] + "," + v[2] + "],[" +
            v[3] + "," + v[4] + "," + v[5] + "," + v[6] +
            "],[0,0,0,0],[9E+09,9E+09,9E+09,9E+09,9E+09,9E+09]];\n";
  }
  text += "\n  PROC main()\n    ConfJ\\Off;\n";
  for (const std::string& n : names)
    text += "    MoveJ " + n + ", v100, fine, tool0\\WObj:=wobj0;\n";
  text += "  ENDPROC\nENDMODULE\n";
  return {{name + ".mod", text}};
}

std::vector<ProgramFile> WriteUr(const std::vector<PlannedPose>& poses, const std::string& name) {
  const std::vector<std::string> names = ProgramPoseNames(ProgramFormat::kUr, poses);
  std::string text = "def " + name + "():\n";
  for (const std::string& l : Header(ProgramFormat::kUr, poses.size())) text += "  # " + l + "\n";
  // pose_inv(t) * t: the zero pose, written without a p[...] literal, which would be read as a
  // robot pose.
  text +=
      "  set_tcp(pose_trans(pose_inv(get_tcp_offset()), get_tcp_offset()))  # TCP zero: the "
      "flange\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::vector<std::string> v = Numbers(PoseConvention::kXyzRotvec, poses[i], "m");
    text += "  " + names[i] + " = p[" + v[0] + ", " + v[1] + ", " + v[2] + ", " + v[3] + ", " +
            v[4] + ", " + v[5] + "]  # " + CommentText(poses[i].id) + GroupNote(poses[i]) + "\n";
  }
  for (const std::string& n : names) text += "  movej(" + n + ", a=0.5, v=0.25)\n";
  text += "end\n";
  return {{name + ".script", text}};
}

// A CSV field: quoted when it holds a separator or a quote, or would start a comment line.
std::string CsvField(const std::string& text) {
  const bool quote = text.find_first_of(",;\t\"") != std::string::npos || text.empty() ||
                     text[0] == '#' || text.rfind("//", 0) == 0 || text.front() == ' ' ||
                     text.back() == ' ';
  if (!quote) return text;
  std::string s = "\"";
  for (char c : text) s += c == '"' ? std::string("\"\"") : std::string(1, c);
  return s + "\"";
}

std::vector<ProgramFile> WriteCsv(const std::vector<PlannedPose>& poses, const std::string& name,
                                  PoseConvention convention) {
  const std::vector<std::string> names = ProgramPoseNames(ProgramFormat::kCsv, poses);
  std::string text;
  for (const std::string& l : Header(ProgramFormat::kCsv, poses.size())) text += "# " + l + "\n";
  text += "# Convention " + PoseConventionName(convention) + ".\nid";
  const std::vector<std::string> columns = PoseValueNames(convention);
  const std::vector<std::string> units = PoseValueUnits(convention, "mm");
  for (size_t k = 0; k < columns.size(); ++k) {
    text += "," + columns[k] + (units[k].empty() ? "" : " [" + units[k] + "]");
  }
  text += "\n";
  for (size_t i = 0; i < poses.size(); ++i) {
    text += CsvField(names[i]);
    for (const std::string& v : Numbers(convention, poses[i], "mm")) text += "," + v;
    text += "\n";
  }
  return {{name + ".csv", text}};
}

}  // namespace

const std::vector<ProgramFormat>& AllProgramFormats() {
  static const std::vector<ProgramFormat> formats = {ProgramFormat::kFanuc, ProgramFormat::kKuka,
                                                     ProgramFormat::kAbb, ProgramFormat::kUr,
                                                     ProgramFormat::kCsv};
  return formats;
}

std::optional<ProgramFormat> ParseProgramFormat(std::string_view name) {
  for (ProgramFormat f : AllProgramFormats()) {
    if (Lower(std::string(name)) == ProgramFormatName(f)) return f;
  }
  return std::nullopt;
}

std::string ProgramFormatName(ProgramFormat format) {
  switch (format) {
    case ProgramFormat::kFanuc:
      return "fanuc";
    case ProgramFormat::kKuka:
      return "kuka";
    case ProgramFormat::kAbb:
      return "abb";
    case ProgramFormat::kUr:
      return "ur";
    case ProgramFormat::kCsv:
      return "csv";
  }
  return "?";
}

std::vector<std::string> ProgramPoseNames(ProgramFormat format,
                                          const std::vector<PlannedPose>& poses) {
  std::vector<std::string> names;
  std::set<std::string> used;
  for (size_t i = 0; i < poses.size(); ++i) {
    const std::string n = std::to_string(i + 1);
    switch (format) {
      case ProgramFormat::kFanuc:
        names.push_back("P[" + n + "]");
        break;
      case ProgramFormat::kKuka:
        names.push_back("XP" + n);
        break;
      case ProgramFormat::kAbb:
      case ProgramFormat::kUr: {
        const std::string id = poses[i].id.empty() ? n : poses[i].id;
        names.push_back(Unique(Identifier("p_" + id, "p", kIdentifierLength), kIdentifierLength,
                               /*case_sensitive=*/false, &used));
        break;
      }
      case ProgramFormat::kCsv: {
        std::string id = poses[i].id;
        for (char& c : id) {
          if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '_';
        }
        const size_t first = id.find_first_not_of(' ');
        id = first == std::string::npos ? ""
                                        : id.substr(first, id.find_last_not_of(' ') - first + 1);
        if (id.empty()) id = "pose_" + n;
        names.push_back(Unique(id, id.size() + 12, /*case_sensitive=*/true, &used));
        break;
      }
    }
  }
  return names;
}

std::vector<ProgramFile> WriteProgram(ProgramFormat format, const std::vector<PlannedPose>& poses,
                                      const std::string& program_name,
                                      PoseConvention csv_convention) {
  if (poses.empty()) throw std::invalid_argument("WriteProgram: no poses");
  for (const PlannedPose& p : poses) {
    const Eigen::Matrix4d& m = p.base_from_flange.matrix();
    if (!m.allFinite() || p.base_from_flange.translation().cwiseAbs().maxCoeff() > 1e7) {
      throw std::invalid_argument("WriteProgram: pose " + p.id +
                                  " is not finite or beyond 10 km of the base");
    }
  }
  const std::string name = ProgramIdentifier(format, program_name);
  switch (format) {
    case ProgramFormat::kFanuc:
      return WriteFanuc(poses, name);
    case ProgramFormat::kKuka:
      return WriteKuka(poses, name);
    case ProgramFormat::kAbb:
      return WriteAbb(poses, name);
    case ProgramFormat::kUr:
      return WriteUr(poses, name);
    case ProgramFormat::kCsv:
      return WriteCsv(poses, name, csv_convention);
  }
  return {};
}

PoseConvention ProgramConvention(ProgramFormat format, PoseConvention csv_convention) {
  switch (format) {
    case ProgramFormat::kFanuc:
      return PoseConvention::kFanucXyzwpr;
    case ProgramFormat::kKuka:
      return PoseConvention::kKukaXyzabc;
    case ProgramFormat::kAbb:
      return PoseConvention::kXyzQuatWxyz;
    case ProgramFormat::kUr:
      return PoseConvention::kXyzRotvec;
    case ProgramFormat::kCsv:
      return csv_convention;
  }
  return csv_convention;
}

std::string ProgramUnits(ProgramFormat format) { return format == ProgramFormat::kUr ? "m" : "mm"; }

}  // namespace spherecal
