#include "app/check_command.h"

#include <algorithm>
#include <map>
#include <vector>

#include "app/commands.h"
#include "core/calibration.h"

namespace spherecal {

int CheckCommand(const std::string& folder, const SessionReadOptions& read, std::ostream& out) {
  const Session s = ReadSession(folder, read);
  const std::vector<std::string> groups =
      EffectiveGroups(s, CalibrationOptions().group_tolerance_deg);
  bool groups_given = true;
  for (const Sample& x : s.samples) groups_given = groups_given && !x.group.empty();
  std::vector<size_t> counts;
  int skipped = 0;
  for (const Sample& x : s.samples) {
    counts.push_back(x.profile.size());
    skipped += x.skipped_points;
  }
  std::vector<size_t> sorted = counts;
  std::sort(sorted.begin(), sorted.end());
  out << "session: " << folder << (s.name.empty() ? "" : " (" + s.name + ")") << "\n";
  out << "units: " << s.units << "; sphere radius " << s.sphere_radius_mm / s.LengthToMm() << " "
      << s.units << "\n";
  out << "pose convention: " << PoseConventionName(s.convention) << "\n";
  out << "profile axes: " << AxisName(s.profile_axes[0]) << "," << AxisName(s.profile_axes[1])
      << " (laser-plane normal: sensor " << AxisName(s.NormalAxis()) << ")\n";
  out << "samples: " << s.samples.size() << "\n";
  out << "points per profile: min " << sorted.front() << ", median " << sorted[sorted.size() / 2]
      << ", max " << sorted.back() << "; no-return points skipped: " << skipped << "\n";
  std::map<std::string, int> per_group;
  std::vector<std::string> order;
  for (const auto& g : groups) {
    if (per_group[g]++ == 0) order.push_back(g);
  }
  out << "groups (" << (groups_given ? "from session.json" : "found by flange orientation")
      << "): " << order.size() << "\n";
  for (const auto& g : order) out << "  " << g << ": " << per_group[g] << " samples\n";
  for (size_t i = 0; i < s.samples.size(); ++i) {
    const Sample& x = s.samples[i];
    out << "  sample " << x.id << ": group " << groups[i] << ", " << x.profile.size() << " points"
        << (x.side ? std::string(", side ") + (*x.side > 0 ? "+" : "-") : std::string()) << "\n";
  }
  out << "OK\n";
  return kExitOk;
}

}  // namespace spherecal
