// The in-process runner in every build, with and without the middleware (SATSIM_WITH_DDS): the papers'
// CMG slew wired in one process, and, in a build without DDS, that nothing of Fast DDS is linked and a
// distributed run is refused with a clear error.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "harness.h"

using namespace satsim::test;

namespace {

std::string CommandOutput(const std::string& command) {
  std::string out;
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(command.c_str(), "r"), pclose);
  if (!p) return out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p.get())) out.append(buf, n);
  return out;
}

}  // namespace

TEST(InProcess, CmgRoll30ReachesThePapersAttitudeInOneProcess) {
  const std::string dir = TestDir("inprocess_cmg");
  const Result r = RunSatsim({"run", SourceDir() + "/scenarios/cmg_roll30.yaml", "--out", dir + "/run",
                              "--inprocess", "--no-plots"}, 38, dir + "/run.txt");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ExpectCompleted(r, dir + "/run");
  const auto m = ReadJson(dir + "/run/summary.json")["metrics"];
  EXPECT_LT(m["final_error_arcmin"].get<double>(), 1.0);
  EXPECT_LT(m["final_rate_degps"].get<double>(), 0.01);
  EXPECT_NEAR(m["delta0"].get<double>(), 3.3, 0.05);
  EXPECT_NEAR(m["psi0"].get<double>(), 2.367, 0.01);
}

TEST(InProcess, TheBuildLinksTheMiddlewareOnlyWhenAskedTo) {
  const std::string libs = CommandOutput("ldd " + BinDir() + "/satsim");
  ASSERT_NE(libs.find("libsatsim_idl"), std::string::npos) << libs;   // (ldd worked)
  EXPECT_NE(libs.find("libfastcdr"), std::string::npos) << libs;   // the message types' CDR
  if (SATSIM_WITH_DDS) GTEST_SKIP() << "a build with DDS";
  EXPECT_EQ(libs.find("libfastrtps"), std::string::npos) << libs;
}

TEST(InProcess, WithoutTheMiddlewareADistributedRunIsRefusedClearly) {
  if (SATSIM_WITH_DDS) GTEST_SKIP() << "a build with DDS runs distributed";
  const std::string dir = TestDir("inprocess_refused");
  const Result r = RunSatsim({"run", SourceDir() + "/scenarios/tumble.yaml", "--out", dir + "/run"}, 38,
                             dir + "/run.txt");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("SATSIM_WITH_DDS=OFF"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--inprocess"), std::string::npos) << r.output;
}
