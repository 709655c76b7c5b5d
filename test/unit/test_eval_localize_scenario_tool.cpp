// Tests of the localize_scenario tool's --trace output: runs the built binary on a short stretch of
// a shipped regression scenario and checks the CSV against the run's own [run] line (the average
// NEES there is the mean of the per-estimate 3-dof NEES, which the trace splits into its position
// and yaw parts) and against what a trace must hold (finite errors, positive sigmas, known states).
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace
{

std::string toolPath()
{
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  const std::string self = n > 0 ? std::string(buf, static_cast<size_t>(n)) : std::string();
  return self.substr(0, self.rfind('/') + 1) + "localize_scenario";
}

struct ToolRun
{
  int status = -1;
  std::string out;
};

ToolRun runTool(const std::string& args)
{
  ToolRun r;
  const std::string cmd = "'" + toolPath() + "' " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p)
    return r;
  char buf[4096];
  while (std::fgets(buf, sizeof(buf), p))
    r.out += buf;
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

struct TraceRow
{
  double t = 0, e_along = 0, e_cross = 0, e_yaw = 0, s_along = 0, s_cross = 0, s_yaw = 0, nees_xy = 0, nees_yaw = 0;
  int lamps = 0;
  std::string state;
  double t_abs = 0, ex = 0, ey = 0, eyaw = 0;  // the stamp and the error in map axes
};

std::vector<TraceRow> readTrace(const std::string& path, std::string* header)
{
  std::vector<TraceRow> rows;
  std::ifstream in(path);
  std::getline(in, *header);
  std::string line;
  while (std::getline(in, line))
  {
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream s(line);
    TraceRow r;
    s >> r.t >> r.e_along >> r.e_cross >> r.e_yaw >> r.s_along >> r.s_cross >> r.s_yaw >> r.nees_xy >> r.nees_yaw >>
        r.lamps >> r.state >> r.t_abs >> r.ex >> r.ey >> r.eyaw;
    if (s.fail())
      ADD_FAILURE() << "unreadable trace row: " << line;
    else
      rows.push_back(r);
  }
  return rows;
}

class LocalizeScenarioTrace : public ::testing::Test
{
protected:
  void SetUp() override
  {
    char tmpl[] = "/tmp/test_localize_scenario_XXXXXX";
    ASSERT_NE(mkdtemp(tmpl), nullptr);
    dir_ = tmpl;
    ASSERT_EQ(access(toolPath().c_str(), X_OK), 0) << "localize_scenario not built at " << toolPath();
  }
  void TearDown() override { std::system(("rm -rf '" + dir_ + "'").c_str()); }
  std::string dir_;
};

TEST_F(LocalizeScenarioTrace, RowsAreTheRunsEstimatesAndTheirNeesMatchesTheRunLine)
{
  const std::string trace = dir_ + "/trace.csv";
  const ToolRun run = runTool("'" CLN_SOURCE_DIR "/test/regression/l_corridor_fast_low.yaml' --package-dir '" CLN_SOURCE_DIR
                              "' --duration 12 --trace '" + trace + "'");
  ASSERT_EQ(run.status, 0) << run.out;
  std::smatch m;
  const std::regex nees_re("NEES ([0-9.]+)");
  ASSERT_TRUE(std::regex_search(run.out, m, nees_re)) << run.out;
  const double run_nees = std::stod(m[1]);

  std::string header;
  const std::vector<TraceRow> rows = readTrace(trace, &header);
  EXPECT_EQ(header, "t,e_along_m,e_cross_m,e_yaw_rad,sigma_along_m,sigma_cross_m,sigma_yaw_rad,nees_xy,nees_yaw,"
                    "lamps_labelled,state,t_abs,ex,ey,eyaw");
  ASSERT_GT(rows.size(), 50u) << "12 s at the scenario's frame rate";
  double nees_sum = 0.0, t_prev = -1.0;
  int labelled = 0;
  for (const TraceRow& r : rows)
  {
    EXPECT_GE(r.t, t_prev) << "rows in time order";
    t_prev = r.t;
    EXPECT_TRUE(std::isfinite(r.e_along) && std::isfinite(r.e_cross) && std::isfinite(r.e_yaw));
    EXPECT_GT(r.s_along, 0.0);
    EXPECT_GT(r.s_cross, 0.0);
    EXPECT_GT(r.s_yaw, 0.0);
    EXPECT_GE(r.nees_xy, 0.0);
    EXPECT_GE(r.nees_yaw, 0.0);
    EXPECT_TRUE(r.state == "OK" || r.state == "DEGRADED" || r.state == "LOST")
        << r.state;
    // The same error in map axes: rotated, so of the same length; the yaw error is the same.
    EXPECT_NEAR(std::hypot(r.ex, r.ey), std::hypot(r.e_along, r.e_cross), 1e-6);
    EXPECT_NEAR(r.eyaw, r.e_yaw, 1e-6);
    EXPECT_NEAR(r.t_abs - rows.front().t_abs, r.t - rows.front().t, 1e-3);
    labelled += r.lamps > 0 ? 1 : 0;
    nees_sum += r.nees_xy + r.nees_yaw;
  }
  EXPECT_GT(labelled, 10) << "the corridor's lamps are labelled";
  // Position and yaw NEES apart ignore the position-yaw correlation, so their sum is near, not
  // equal to, the 3-dof NEES of the run line.
  const double trace_nees = nees_sum / static_cast<double>(rows.size());
  EXPECT_NEAR(trace_nees, run_nees, 0.5 * run_nees) << "trace " << trace_nees << ", run line " << run_nees;
}

TEST_F(LocalizeScenarioTrace, AnUnwritableTraceIsAnError)
{
  const ToolRun run = runTool("'" CLN_SOURCE_DIR "/test/regression/l_corridor_fast_low.yaml' --package-dir '" CLN_SOURCE_DIR
                              "' --duration 2 --trace /nonexistent/dir/trace.csv");
  EXPECT_NE(run.status, 0);
  EXPECT_NE(run.out.find("cannot write /nonexistent/dir/trace.csv"), std::string::npos) << run.out;
}

}  // namespace
