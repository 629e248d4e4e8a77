// Beyond one host (issue 21, docs/multi-host.md): a run whose processes live in two network namespaces
// joined by a veth pair — each namespace with its own address of this test's private range, no route
// anywhere else, multicast off — discovering through a Fast DDS discovery server in the first namespace,
// gives the one-host truth bit for bit. The second namespace's processes are the scenario's `external`
// ones (the FSW and the magnetorquers: the closed loop crosses the link every step). Shared memory is off
// (the containers' profile, docker/satsim_profiles_docker.xml: UDP only), so every sample crosses the veth
// pair as it would cross a network. Needs root (CI is); skipped with the reason where namespaces cannot
// be made.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <thread>

#include "harness.h"

using namespace satsim::test;

namespace {

int Sh(const std::string& cmd) {
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// The two namespaces and the veth pair between them, removed at the end whatever happens.
struct Namespaces {
  std::string a, b, addr_a, addr_b;
  bool made = false;
  explicit Namespaces(int tag) {
    a = "satsim_mh" + std::to_string(tag) + "a";
    b = "satsim_mh" + std::to_string(tag) + "b";
    const std::string subnet = "10.213." + std::to_string(tag % 250) + ".";
    addr_a = subnet + "1";
    addr_b = subnet + "2";
    const std::string va = "smh" + std::to_string(tag) + "a", vb = "smh" + std::to_string(tag) + "b";
    made = Sh("ip netns add " + a + " 2>/dev/null && ip netns add " + b + " && ip link add " + va + " type veth peer name " +
              vb + " && ip link set " + va + " netns " + a + " && ip link set " + vb + " netns " + b + " && ip -n " + a +
              " addr add " + addr_a + "/30 dev " + va + " && ip -n " + b + " addr add " + addr_b + "/30 dev " + vb +
              " && ip -n " + a + " link set " + va + " up multicast off && ip -n " + b + " link set " + vb +
              " up multicast off && ip -n " + a + " link set lo up && ip -n " + b + " link set lo up") == 0;
  }
  ~Namespaces() {
    Sh("ip netns pids " + a + " 2>/dev/null | xargs -r kill -9 2>/dev/null; ip netns pids " + b +
       " 2>/dev/null | xargs -r kill -9 2>/dev/null; ip netns del " + a + " 2>/dev/null; ip netns del " + b + " 2>/dev/null");
  }
};

}  // namespace

TEST(MultiHost, TwoNetworkNamespacesThroughADiscoveryServerGiveTheOneHostTruthBitForBit) {
  if (geteuid() != 0) GTEST_SKIP() << "network namespaces need root: not run as root";
  const int tag = static_cast<int>(getpid() % 100000);
  Namespaces ns(tag);
  if (!ns.made) GTEST_SKIP() << "network namespaces and a veth pair cannot be made here (ip netns add / ip link add failed)";
  const std::string dir = TestDir("multihost");
  // Isolated: each namespace has its link's route only (no default route: nothing else is reachable), and
  // multicast is off on both ends of the pair.
  Sh("ip -n " + ns.b + " route > " + dir + "/route_b.txt; ip -n " + ns.a + " link show > " + dir + "/links_a.txt");
  const std::string route = ReadFile(dir + "/route_b.txt");
  EXPECT_EQ(route.find("default"), std::string::npos) << route;
  EXPECT_NE(route.find(ns.addr_b), std::string::npos) << route;
  const std::string links = ReadFile(dir + "/links_a.txt");
  const size_t veth = links.find("smh" + std::to_string(tag) + "a");
  ASSERT_NE(veth, std::string::npos) << links;
  EXPECT_EQ(links.substr(veth, links.find('\n', veth) - veth).find("MULTICAST"), std::string::npos) << links;

  // The one-host run, and the same scenario with the FSW and the magnetorquers external.
  const std::string base = ClosedLoopCut(dir + "/base.yaml", 600);
  const std::string split = ClosedLoopCut(dir + "/split.yaml", 600, [](YAML::Node& r) {
    NodeNamed(r, "fsw")["external"] = true;
    NodeNamed(r, "mtb")["external"] = true;
  });
  const Result one = RunSatsim({"run", base, "--out", dir + "/one", "--no-plots"}, 80, dir + "/one.log");
  ExpectCompleted(one, dir + "/one");

  // Every participant of both namespaces: UDP only (the containers' profile: no loopback whitelist, no
  // shared memory), no data-sharing, discovery through the server in the first namespace.
  const std::string env = "env SATSIM_DDS_PROFILE=" + SourceDir() + "/docker/satsim_profiles_docker.xml" +
                          " SATSIM_DDS_DATA_SHARING=off SATSIM_DISCOVERY_SERVER=" + ns.addr_a + ":11811" +
                          " SATSIM_DOMAIN_ID=80 SATSIM_RUN_ID=multihost" + std::to_string(tag) + " ";
  Background server("ip netns exec " + ns.a + " /usr/bin/fast-discovery-server -i 0 -l " + ns.addr_a + " -p 11811",
                    dir + "/server.log");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  Background launcher("ip netns exec " + ns.a + " " + env + BinDir() + "/satsim run " + split + " --out " + dir +
                          "/split --no-plots --run-id multihost" + std::to_string(tag),
                      dir + "/split.log");
  Background fsw("ip netns exec " + ns.b + " " + env + BinDir() + "/satsim-fsw --scenario " + split +
                     " --process fsw --out " + dir + "/split",
                 dir + "/fsw.log");
  Background mtb("ip netns exec " + ns.b + " " + env + BinDir() + "/satsim-devices --scenario " + split +
                     " --process mtb --out " + dir + "/split",
                 dir + "/mtb.log");
  EXPECT_EQ(launcher.Wait(240), 0) << ReadFile(dir + "/split.log");
  EXPECT_EQ(fsw.Wait(30), 0) << ReadFile(dir + "/fsw.log");
  EXPECT_EQ(mtb.Wait(30), 0) << ReadFile(dir + "/mtb.log");
  const auto summary = ReadJson(dir + "/split/summary.json");
  EXPECT_EQ(summary["result"], "completed") << summary.dump(2);
  EXPECT_EQ(summary["steps"], 601);
  // The FSW in the other namespace wrote its status; the truth is the one host's, byte for byte.
  EXPECT_NE(ReadFile(dir + "/fsw.log").find("run complete after 601 steps"), std::string::npos);
  EXPECT_TRUE(ReadFile(dir + "/split/truth.csv") == ReadFile(dir + "/one/truth.csv"));
  EXPECT_GT(ReadFile(dir + "/one/truth.csv").size(), 10000u);
  // And the samples did cross the pair (every step: sensor samples one way, dipole commands the other).
  const std::string va = "smh" + std::to_string(tag) + "a";
  Sh("ip netns exec " + ns.a + " cat /sys/class/net/" + va + "/statistics/tx_bytes /sys/class/net/" + va +
     "/statistics/rx_bytes > " + dir + "/bytes.txt");
  std::ifstream bytes(dir + "/bytes.txt");
  uint64_t tx = 0, rx = 0;
  bytes >> tx >> rx;
  EXPECT_GT(tx, 200000u) << "bytes sent from the first namespace";
  EXPECT_GT(rx, 200000u) << "bytes received by the first namespace";
  std::printf("veth pair: %llu bytes from the first namespace, %llu into it\n", static_cast<unsigned long long>(tx),
              static_cast<unsigned long long>(rx));
}
