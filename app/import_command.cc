#include "app/import_command.h"

#include "app/paths.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <random>
#include <set>

#include <CLI/CLI.hpp>

#include "core/calibration.h"
#include "core/error.h"
#include "core/import.h"
#include "core/import_text.h"
#include "core/session_io.h"

namespace spherecal {
namespace fs = std::filesystem;

namespace {

std::string Values(const ImportedPose& pose) {
  const std::vector<std::string> names = PoseValueNames(pose.convention);
  std::string s;
  for (size_t k = 0; k < pose.values.size(); ++k) {
    s += (k ? " " : "") + names[k] + "=" + FormatDouble(pose.values[k]);
  }
  return s;
}

// "line 12", or "prog.dat:12" for a KUKA program's position declared in its .dat.
std::string Where(const ImportedPose& p) {
  return (p.file.empty() ? std::string("line ") : fs::path(p.file).filename().string() + ":") +
         std::to_string(p.line);
}

void PrintPoses(const PoseFile& file, std::ostream& out) {
  out << "declaration order (" << file.declared.size() << "):\n";
  for (const ImportedPose& p : file.declared) {
    out << "  " << p.name << "  "
        << (p.file.empty() ? std::string("line ") : fs::path(p.file).filename().string() + ":")
        << p.line << "  " << Values(p) << (p.config.empty() ? "" : "  config '" + p.config + "'")
        << (p.frame.empty() ? "" : "  frame '" + p.frame + "'") << "\n";
  }
  if (!file.motion_order) {
    out << "motion order: none (no motion instructions); declaration order is used\n";
    return;
  }
  out << "motion order (" << file.motion_order->size() << ", used):";
  for (size_t i : *file.motion_order) out << " " << file.declared[i].name;
  out << "\n";
}

// Refuses an output folder that holds an input; then checks it may be written (StagedFolder).
void CheckOutputFolder(const fs::path& folder, const std::vector<fs::path>& inputs, bool force) {
  std::error_code ec;
  const fs::path out = fs::weakly_canonical(fs::absolute(folder, ec), ec);
  for (const fs::path& input : inputs) {
    const fs::path in = fs::weakly_canonical(fs::absolute(input, ec), ec);
    if (std::mismatch(out.begin(), out.end(), in.begin(), in.end()).first == out.end()) {
      throw InputError("--out: '" + folder.string() + "' holds the input " + input.string() +
                       "; spherecal never modifies its inputs");
    }
  }
  StagedFolder::Check(folder, force, "--out");
}

// Writes the session into a staging folder beside `folder`, validates it as `check` does and
// swaps it into place. A validation error names the session folder, not the staging one.
Session WriteValidated(const Session& session, const fs::path& folder, bool force,
                       const SessionReadOptions& limits) {
  StagedFolder staged(folder, force, "--out");
  WriteSessionFiles(session, staged.staging());
  Session written;
  try {
    written = ReadSession(staged.staging(), limits);
  } catch (const InputError& e) {
    std::string message = e.what();
    const std::string from = staged.staging().string(), to = folder.string();
    for (size_t at = message.find(from); at != std::string::npos; at = message.find(from, at)) {
      message.replace(at, from.size(), to);
      at += to.size();
    }
    throw InputError(message + " (in the session being written; nothing was written)");
  }
  staged.Commit();
  written.folder = folder;
  return written;
}

void PrintSummary(const Session& s, const fs::path& folder, std::ostream& out) {
  std::vector<size_t> counts;
  int skipped = 0;
  for (const Sample& x : s.samples) {
    counts.push_back(x.profile.size());
    skipped += x.skipped_points;
  }
  std::sort(counts.begin(), counts.end());
  out << "wrote " << folder.string() << ": " << s.samples.size() << " samples ("
      << PoseConventionName(s.convention) << ", " << s.units << "), sphere radius "
      << FormatDouble(s.sphere_radius_mm) << " mm, profile axes " << AxisName(s.profile_axes[0])
      << "," << AxisName(s.profile_axes[1]) << "\n";
  out << "points per profile: min " << counts.front() << ", median " << counts[counts.size() / 2]
      << ", max " << counts.back() << "; no-return points skipped: " << skipped << "\n";
  const std::vector<std::string> groups =
      EffectiveGroups(s, CalibrationOptions().group_tolerance_deg);
  std::map<std::string, int> per_group;
  std::vector<std::string> order;
  for (const std::string& g : groups) {
    if (per_group[g]++ == 0) order.push_back(g);
  }
  out << "groups found by flange orientation: " << order.size() << " (";
  for (size_t k = 0; k < order.size() && k < 8; ++k) {
    out << (k ? ", " : "") << order[k] << ": " << per_group[order[k]];
  }
  out << (order.size() > 8 ? ", ..." : "") << ")\n";
  out << "checked like `spherecal check`: OK; next: spherecal calibrate " << folder.string()
      << "\n";
}

}  // namespace

void AddImportOptions(CLI::App* import, ImportCommandOptions* o) {
  import
      ->add_option("--poses", o->poses,
                   "Robot poses: FANUC .ls, KUKA .dat, ABB .mod/.prg, UR .script/.txt or .csv")
      ->required();
  import->add_option("--profiles", o->profiles,
                     "Profile files, a folder or a glob (OpenCV .yaml/.xml or .csv)");
  import->add_option("--radius", o->radius_mm, "Certified sphere radius, mm");
  import->add_option("--out", o->out, "Session folder to write");
  import->add_option("--convention", o->convention,
                     "Pose convention (needed for x,y,z,rx,ry,rz tables: xyz_rotvec or "
                     "staubli_xyzrxryrz)");
  import->add_option("--units", o->units, "Pose units mm or m (default: the file's)");
  import->add_option("--profile-units", o->profile_units, "Profile units mm or m")
      ->capture_default_str();
  import->add_option("--profile-axes", o->profile_axes,
                     "Sensor axes kept from the profiles, e.g. y,z (default: detected)");
  import->add_option("--profile-key", o->profile_key, "OpenCV FileStorage node of the points");
  import->add_option("--side", o->side, "Record this side (+ or -) for every sample");
  import
      ->add_option("--pair-by", o->pair_by,
                   "order (natural order of file names) or name (P[12] <-> scan_12)")
      ->capture_default_str();
  import->add_option("--name", o->name, "Session name");
  import->add_flag("--force", o->force, "Replace an existing session folder");
  import->add_flag("--list", o->list,
                   "Print the parsed poses, profiles and pairing; write nothing");
}

int RunImportCommand(const ImportCommandOptions& o, std::ostream& out) {
  // Options first: nothing is read before they are known to be valid.
  PoseImportOptions pose_options;
  if (!o.convention.empty()) {
    pose_options.convention = ParsePoseConvention(o.convention);
    if (!pose_options.convention) {
      std::string names;
      for (auto c : AllPoseConventions())
        names += (names.empty() ? "" : ", ") + PoseConventionName(c);
      throw InputError("--convention: '" + o.convention + "' is unknown; expected one of " + names);
    }
  }
  if (!o.units.empty() && o.units != "mm" && o.units != "m") {
    throw InputError("--units: '" + o.units + "': expected mm or m");
  }
  pose_options.units = o.units;
  pose_options.max_bytes = o.limits.max_session_json_bytes;
  if (o.profile_units != "mm" && o.profile_units != "m") {
    throw InputError("--profile-units: '" + o.profile_units + "': expected mm or m");
  }
  if (o.pair_by != "order" && o.pair_by != "name") {
    throw InputError("--pair-by: '" + o.pair_by + "': expected order or name");
  }
  if (!o.side.empty() && o.side != "+" && o.side != "-") {
    throw InputError("--side: '" + o.side + "': expected + or -");
  }
  std::optional<std::array<int, 2>> forced_axes;
  if (!o.profile_axes.empty()) forced_axes = ParseProfileAxesFlag(o.profile_axes);
  if (!o.list) {
    if (o.profiles.empty()) throw InputError("--profiles: required (files, a folder or a glob)");
    if (o.out.empty()) throw InputError("--out: required (the session folder to write)");
    if (o.radius_mm == 0.0) {
      throw InputError(
          "--radius: the certified sphere radius in mm is required, e.g. "
          "--radius 34.75");
    }
    if (!(o.radius_mm > 0.0) || o.radius_mm > 1e4) {
      throw InputError("--radius: " + FormatDouble(o.radius_mm) +
                       " is not a sphere radius: expected a number of mm from 1 to 10000, e.g. "
                       "--radius 34.75");
    }
    if (o.radius_mm < 1.0) {
      throw InputError("--radius: " + FormatDouble(o.radius_mm) +
                       " mm is no calibration sphere; the radius is in mm (metres given?)");
    }
  }
  fs::path folder(o.out);
  while (!folder.empty() && folder.filename().empty()) folder = folder.parent_path();

  // Poses.
  const PoseFile poses = ParsePoseFile(o.poses, pose_options);
  if (poses.declared.size() > o.limits.max_samples) {
    throw InputError(o.poses + ": " + std::to_string(poses.declared.size()) +
                     " poses exceed the limit of " + std::to_string(o.limits.max_samples) +
                     " samples (raise it with --max-samples)");
  }
  out << "poses: " << o.poses << " (" << poses.format << "): " << poses.declared.size()
      << " declared, " << PoseConventionName(poses.convention) << ", " << poses.units
      << (poses.units_assumed ? " (assumed)" : "")
      << "; order: " << (poses.motion_order ? "the program's motion instructions" : "declaration")
      << "\n";
  for (const std::string& w : poses.warnings) out << "warning: " << w << "\n";
  if (o.list) PrintPoses(poses, out);
  if (o.profiles.empty()) return 0;  // --list with poses only.

  // Profiles.
  const std::vector<fs::path> files = ListProfileFiles(o.profiles);
  if (files.size() > o.limits.max_samples) {
    throw InputError("--profiles: " + std::to_string(files.size()) +
                     " profile files exceed the limit of " + std::to_string(o.limits.max_samples) +
                     " samples (raise it with --max-samples)");
  }
  std::vector<fs::path> inputs = files;
  inputs.push_back(o.poses);
  if (!o.list) CheckOutputFolder(folder, inputs, o.force);
  ProfileReadOptions profile_options;
  profile_options.length_to_mm = o.profile_units == "m" ? 1000.0 : 1.0;
  profile_options.key = o.profile_key;
  profile_options.max_bytes = o.limits.max_profile_bytes;
  profile_options.max_points = o.limits.max_points_per_profile;
  profile_options.max_nesting = o.limits.max_json_depth;
  std::vector<ImportedProfile> profiles;
  double largest = 0.0;
  for (const fs::path& f : files) {
    profiles.push_back(ReadProfileFile(f, profile_options));
    for (const Eigen::Vector3d& r : profiles.back().rows)
      largest = std::max(largest, r.cwiseAbs().maxCoeff());
  }
  std::vector<std::string> warnings;
  const std::array<int, 2> axes = ChooseProfileAxes(profiles, forced_axes, &warnings);
  out << "profiles: " << files.size() << (files.size() == 1 ? " file (" : " files (first: ")
      << profiles.front().format << ")"
      << "; profile axes " << AxisName(axes[0]) << "," << AxisName(axes[1])
      << " (laser-plane normal " << AxisName(3 - axes[0] - axes[1])
      << (forced_axes ? ", as given" : ", detected") << ")\n";
  if (largest > 0.0 && largest < 1.0 && o.profile_units == "mm") {
    warnings.push_back(
        "profile coordinates are all below 1 mm: are they in metres "
        "(--profile-units m)?");
  }
  for (const std::string& w : warnings) out << "warning: " << w << "\n";

  // Pairing.
  const std::vector<ImportedPose> ordered = poses.Ordered();
  const Pairing pairing = PairPosesWithProfiles(
      ordered, o.poses, files, o.pair_by == "name" ? PairBy::kName : PairBy::kOrder);
  out << "pairing by " << o.pair_by << " ("
      << (o.pair_by == "name" ? "number in the pose name = last number in the file name"
                              : std::string(poses.motion_order ? "motion" : "declaration") +
                                    " order of the poses, natural order of the file names")
      << "):\n";
  for (const auto& [i, k] : pairing.pairs) {
    out << "  " << ordered[i].name << " (" << Where(ordered[i]) << ") <- " << files[k].string()
        << " (" << profiles[k].rows.size() << " points"
        << (profiles[k].skipped_points
                ? ", " + std::to_string(profiles[k].skipped_points) + " no return"
                : std::string())
        << ")\n";
  }
  for (size_t i : pairing.unpaired_poses) {
    out << "  " << ordered[i].name << " (" << Where(ordered[i]) << "): no profile, not used\n";
  }
  for (const std::string& w : pairing.warnings) out << "warning: " << w << "\n";
  if (o.list) {
    out << "--list: nothing written\n";
    return 0;
  }

  // The session.
  Session session;
  session.name = !o.name.empty() ? o.name
                                 : "imported from " + fs::path(o.poses).filename().string() +
                                       " and " + std::to_string(pairing.pairs.size()) + " profiles";
  session.units = poses.units;
  session.sphere_radius_mm = o.radius_mm;
  session.convention = poses.convention;
  session.profile_axes = axes;
  // Ids keep the letters, digits and "_-." of the pose names; names that become one id ("P 1"
  // and "P1", or "P1" twice from two programs' listings) get "-2", "-3", ... until unique, so
  // that no two samples share an id or a profile file.
  std::set<std::string> taken;
  for (const auto& [i, k] : pairing.pairs) {
    const ImportedPose& pose = ordered[i];
    Sample sample;
    const std::string base = [&] {
      const std::string cleaned = SampleIdFromName(pose.name);
      return cleaned.empty() ? "pose" + std::to_string(i + 1) : cleaned;
    }();
    std::string id = base;
    for (int n = 2; taken.count(id) > 0; ++n) id = base + "-" + std::to_string(n);
    taken.insert(id);
    if (id != base) {
      out << "note: pose '" << import_text::Excerpt(pose.name) << "' is sample " << id << " ("
          << base << " is taken)\n";
    }
    sample.id = id;
    sample.pose_values = pose.values;
    sample.base_from_flange = pose.transform;
    sample.profile_path = "profiles/" + id + ".csv";
    if (!o.side.empty()) sample.side = o.side == "+" ? 1 : -1;
    sample.config = pose.config;
    sample.profile = ProfileInPlane(profiles[k], axes);
    sample.skipped_points = profiles[k].skipped_points;
    session.samples.push_back(std::move(sample));
  }
  if (session.samples.empty()) throw InputError(o.poses + ": no pose has a profile");

  CheckOutputFolder(folder, inputs, o.force);  // Again: it may have appeared meanwhile.
  const Session written = WriteValidated(session, folder, o.force, o.limits);
  PrintSummary(written, folder, out);
  return 0;
}

}  // namespace spherecal
