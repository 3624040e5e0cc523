// The paper's evaluation (eq. 11-13): sphere centres in the base frame, group means and spread,
// per-sample deviation, and deviation between group means. These measure consistency, not
// accuracy: a biased hand-eye can be perfectly consistent.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace spherecal {

struct GroupStats {
  std::string name;
  int used = 0;                                    // Samples that entered the mean.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  // Eq. 11, mm.
  double sigma = 0.0;  // Eq. 12: sqrt(sum ||x_i - mean||^2 / (n - 1)), mm; 0 when n < 2.
};

struct BetweenGroups {
  std::string a, b;
  double delta_d = 0.0;  // ||mean_a - mean_b||, mm.
};

// Group statistics of base-frame centres. `groups[i]` names the group of centres[i]; only
// entries with used[i] enter the statistics. Groups appear in order of first appearance.
std::vector<GroupStats> ComputeGroupStats(const std::vector<Eigen::Vector3d>& centers,
                                          const std::vector<std::string>& groups,
                                          const std::vector<bool>& used);

// Eq. 13: ||x_i - mean of its group|| for every entry (used or not), mm. Entries whose group
// has fewer than two used members (a lone sample is its own mean) get the distance to the mean
// of all used centres.
std::vector<double> ComputeDeltaD(const std::vector<Eigen::Vector3d>& centers,
                                  const std::vector<std::string>& groups,
                                  const std::vector<GroupStats>& stats);

// ||mean_a - mean_b|| for every pair of groups with at least one used sample.
std::vector<BetweenGroups> ComputeBetweenGroups(const std::vector<GroupStats>& stats);

}  // namespace spherecal
