#include "core/evaluation.h"

#include <cmath>
#include <map>

namespace spherecal {

std::vector<GroupStats> ComputeGroupStats(const std::vector<Eigen::Vector3d>& centers,
                                          const std::vector<std::string>& groups,
                                          const std::vector<bool>& used) {
  std::vector<GroupStats> stats;
  std::map<std::string, size_t> index;
  for (size_t i = 0; i < centers.size(); ++i) {
    auto [it, inserted] = index.emplace(groups[i], stats.size());
    if (inserted) stats.push_back(GroupStats{groups[i]});
    if (!used[i]) continue;
    GroupStats& g = stats[it->second];
    ++g.used;
    g.mean += centers[i];
  }
  for (GroupStats& g : stats) {
    if (g.used > 0) g.mean /= g.used;
  }
  std::vector<double> sum_sq(stats.size(), 0.0);
  for (size_t i = 0; i < centers.size(); ++i) {
    if (used[i])
      sum_sq[index[groups[i]]] += (centers[i] - stats[index[groups[i]]].mean).squaredNorm();
  }
  for (size_t k = 0; k < stats.size(); ++k) {
    stats[k].sigma = stats[k].used > 1 ? std::sqrt(sum_sq[k] / (stats[k].used - 1)) : 0.0;
  }
  return stats;
}

std::vector<double> ComputeDeltaD(const std::vector<Eigen::Vector3d>& centers,
                                  const std::vector<std::string>& groups,
                                  const std::vector<GroupStats>& stats) {
  Eigen::Vector3d all = Eigen::Vector3d::Zero();
  int n = 0;
  std::map<std::string, const GroupStats*> by_name;
  for (const GroupStats& g : stats) {
    by_name[g.name] = &g;
    all += g.mean * g.used;
    n += g.used;
  }
  if (n > 0) all /= n;
  std::vector<double> d(centers.size(), 0.0);
  for (size_t i = 0; i < centers.size(); ++i) {
    auto it = by_name.find(groups[i]);
    // A group of one is its own mean: eq. 13 would say 0, so compare with all samples.
    const bool has_mean = it != by_name.end() && it->second->used > 1;
    d[i] = (centers[i] - (has_mean ? it->second->mean : all)).norm();
  }
  return d;
}

std::vector<BetweenGroups> ComputeBetweenGroups(const std::vector<GroupStats>& stats) {
  std::vector<BetweenGroups> out;
  for (size_t a = 0; a < stats.size(); ++a) {
    for (size_t b = a + 1; b < stats.size(); ++b) {
      if (stats[a].used == 0 || stats[b].used == 0) continue;
      out.push_back({stats[a].name, stats[b].name, (stats[a].mean - stats[b].mean).norm()});
    }
  }
  return out;
}

}  // namespace spherecal
