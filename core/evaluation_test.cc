// The paper's Table 1 through eq. 11-13 must give the paper's printed numbers.
#include "core/evaluation.h"

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

namespace spherecal {
namespace {

struct Table {
  std::vector<Eigen::Vector3d> centers;
  std::vector<std::string> groups;
};

Table ReadPaperTable() {
  Table t;
  std::ifstream in(std::string(SPHERECAL_SOURCE_DIR) +
                   "/resources/reference-data/paper-table1.csv");
  EXPECT_TRUE(in.good());
  std::string line;
  bool header = true;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header) {
      header = false;
      continue;
    }
    std::stringstream ss(line);
    std::string group, index, x, y, z;
    std::getline(ss, group, ',');
    std::getline(ss, index, ',');
    std::getline(ss, x, ',');
    std::getline(ss, y, ',');
    std::getline(ss, z, ',');
    t.groups.push_back(group);
    t.centers.emplace_back(std::stod(x), std::stod(y), std::stod(z));
  }
  return t;
}

TEST(EvaluationTest, PaperTable1MeansAndSigma) {
  const Table t = ReadPaperTable();
  ASSERT_EQ(t.centers.size(), 30u);
  const auto stats = ComputeGroupStats(t.centers, t.groups, std::vector<bool>(30, true));
  ASSERT_EQ(stats.size(), 3u);
  // Printed means (the paper rounds to 2 decimals).
  const Eigen::Vector3d printed[3] = {
      {1253.25, -12.70, 600.05}, {1253.60, -12.53, 599.68}, {1253.54, -12.36, 599.67}};
  for (int g = 0; g < 3; ++g) {
    EXPECT_EQ(stats[g].used, 10);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(stats[g].mean[k], printed[g][k], 0.0051) << g << k;
  }
  EXPECT_EQ(stats[0].name, "x");
  // sigma_y and sigma_z as printed, to the 4th decimal (the paper worked from unrounded data:
  // the rounded table gives 0.72924 and 0.70009); sigma_x from the rounded table is 1.1588.
  EXPECT_NEAR(stats[1].sigma, 0.7293, 1e-4);
  EXPECT_NEAR(stats[2].sigma, 0.7001, 1e-4);
  EXPECT_NEAR(stats[0].sigma, 1.1588, 5e-5);
}

TEST(EvaluationTest, PaperTable1DeltaD) {
  const Table t = ReadPaperTable();
  const std::vector<bool> used(30, true);
  const auto stats = ComputeGroupStats(t.centers, t.groups, used);
  const auto dd = ComputeDeltaD(t.centers, t.groups, stats);
  int above = 0;
  for (double d : dd) above += d > 0.6;
  EXPECT_EQ(above, 13);  // The rounded table gives 13 (the paper says 11 from unrounded data).
  // Hand-computed: sample x1 against the x mean.
  const Eigen::Vector3d x1(1251.79, -14.05, 601.01);
  EXPECT_NEAR(dd[0], (x1 - stats[0].mean).norm(), 1e-12);
  const auto between = ComputeBetweenGroups(stats);
  ASSERT_EQ(between.size(), 3u);
  EXPECT_EQ(between[0].a, "x");
  EXPECT_EQ(between[0].b, "y");
  EXPECT_NEAR(between[0].delta_d, (stats[0].mean - stats[1].mean).norm(), 1e-12);
}

TEST(EvaluationTest, UnusedSamplesDoNotEnterTheMeanButGetDeltaD) {
  const std::vector<Eigen::Vector3d> c = {{0, 0, 0}, {2, 0, 0}, {10, 0, 0}};
  const std::vector<std::string> g = {"a", "a", "a"};
  const auto stats = ComputeGroupStats(c, g, {true, true, false});
  EXPECT_EQ(stats[0].used, 2);
  EXPECT_NEAR(stats[0].mean.x(), 1.0, 1e-15);
  EXPECT_NEAR(stats[0].sigma, std::sqrt(2.0), 1e-15);  // sqrt((1 + 1) / (2 - 1)).
  const auto dd = ComputeDeltaD(c, g, stats);
  EXPECT_NEAR(dd[2], 9.0, 1e-15);
}

TEST(EvaluationTest, SingleSampleGroupHasZeroSigmaAndDeltaDAgainstAll) {
  const std::vector<Eigen::Vector3d> c = {{1, 2, 3}, {0, 0, 0}, {2, 0, 0}};
  const std::vector<std::string> g = {"a", "b", "b"};
  const auto stats = ComputeGroupStats(c, g, {true, true, true});
  EXPECT_EQ(stats[0].sigma, 0.0);
  const auto dd = ComputeDeltaD(c, g, stats);
  // The mean of all three is (1, 2/3, 1): sample a is 4/3 in y and 2 in z from it.
  EXPECT_NEAR(dd[0], std::sqrt(16.0 / 9.0 + 4.0), 1e-12);
  EXPECT_NEAR(dd[1], 1.0, 1e-12);
}

}  // namespace
}  // namespace spherecal
