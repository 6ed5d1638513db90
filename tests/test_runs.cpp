// The helpers behind `apiary compare` and `apiary reproduce` (apiary/app/runs.hpp).
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>

#include "apiary/app/runs.hpp"

namespace apiary {
namespace {

TracePoint Point(int cycle, long long evals, double J) {
  TracePoint p;
  p.cycle = cycle;
  p.evaluations = evals;
  p.best.J = J;
  return p;
}

TEST(BestPerCycle, IsTheStepFunctionOfTheTrace) {
  RunResult r;
  r.trace = {Point(1, 10, 5.0), Point(3, 30, 2.0), Point(4, 40, 1.0)};
  const app::PerCycle pc = app::BestPerCycle(r, 5);
  ASSERT_EQ(pc.J.size(), 6u);
  EXPECT_TRUE(std::isnan(pc.J[0]) && std::isnan(pc.evaluations[0]));  // before the first point
  const double J[] = {5.0, 5.0, 2.0, 1.0, 1.0};
  const double ev[] = {10, 10, 30, 40, 40};
  for (int c = 1; c <= 5; ++c) {
    EXPECT_EQ(pc.J[c], J[c - 1]) << c;
    EXPECT_EQ(pc.evaluations[c], ev[c - 1]) << c;
  }
}

TEST(Statistics, MeanMedianAndSampleStd) {
  EXPECT_EQ(app::Mean({1, 2, 6}), 3.0);
  EXPECT_EQ(app::Median({5, 1, 3}), 3.0);
  EXPECT_EQ(app::Median({4, 1, 3, 2}), 2.5);
  EXPECT_DOUBLE_EQ(app::Std({1, 2, 3, 4}), std::sqrt(5.0 / 3.0));
  EXPECT_EQ(app::Std({7}), 0.0);
  EXPECT_TRUE(std::isnan(app::Mean({})) && std::isnan(app::Median({})));
}

TEST(ParallelRuns, RunsEveryTaskOnceAndRethrowsTheFirstFailure) {
  std::atomic<int> sum{0};
  app::ParallelRuns(100, 3, "t", "never", [&](int t) {
    sum += t;
    return std::string();
  });
  EXPECT_EQ(sum, 99 * 100 / 2);
  EXPECT_THROW(app::ParallelRuns(50, 2, "t", "never",
                                 [](int t) -> std::string {
                                   if (t == 7) throw std::runtime_error("task 7");
                                   return "";
                                 }),
               std::runtime_error);
  EXPECT_THROW(app::ParallelRuns(1, 1, "t", "sometimes", [](int) { return std::string(); }),
               std::invalid_argument);  // the progress mode is checked
}

TEST(MakeDirectories, MakesParentsAndNamesTheFlagWhenAPartIsAFile) {
  char tmpl[] = "/tmp/apiary-runs-XXXXXX";
  ASSERT_NE(mkdtemp(tmpl), nullptr);
  const std::string root = tmpl;
  app::MakeDirectories(root + "/a/b/c", "--out");
  app::MakeDirectories(root + "/a/b/c", "--out");  // existing: fine
  std::ofstream(root + "/a/b/c/file") << "x";
  std::ofstream(root + "/a/f") << "x";
  try {
    app::MakeDirectories(root + "/a/f/g", "--logs");
    ADD_FAILURE() << "a file in the path was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "--logs: '" + root + "/a/f' exists and is not a directory");
  }
  std::remove((root + "/a/b/c/file").c_str());
  std::remove((root + "/a/f").c_str());
  for (const char* d : {"/a/b/c", "/a/b", "/a", ""}) rmdir((root + d).c_str());
}

}  // namespace
}  // namespace apiary
