// One unit test per node kind not covered by plant_node_test and device_nodes_test, on the in-process
// bus: the node under test is built from its scenario entry (MakeNode), and a probe node stands in for
// the rest of the loop, writing chosen inputs and keeping every output. Expectations come from the
// stimulus and from independent truth (the plant's own outputs, analytic geometry), not from the
// node's algorithm re-run.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <set>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>

#include "recording.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/ephemeris.h"
#include "satsim/astro/epoch.h"
#include "satsim/astro/kepler.h"
#include "satsim/fsw/slew_guidance.h"
#include "satsim/ground/site.h"
#include "satsim/link/telecommand_frame.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/host.h"
#include "satsim/runtime/inprocess_bus.h"
#include "satsim/runtime/topics.h"

using namespace satsim;
using namespace satsim::runtime;
using Eigen::Vector3d;

namespace {

using constants::kDeg;
constexpr int64_t kSecond = 1'000'000'000;

// Stands in for every node the scenario leaves out: writes what `act` writes at each of its steps and
// keeps every sample of the topics it reads (ports are named by their topics).
class Probe final : public Node {
 public:
  Probe(uint16_t spacecraft_id, int64_t period_ns) : Node("probe", spacecraft_id), period_ns_(period_ns) {}

  template <class T>
  const std::vector<T>& Read(const std::string& topic, QosKind qos = QosKind::kData) {
    auto c = std::make_unique<Collector<T>>();
    c->in = &DeclareInput<T>(topic, topic, qos);
    auto& samples = c->samples;
    collectors_.push_back(std::move(c));
    return samples;
  }
  template <class T>
  Output<T>& Write(const std::string& topic, QosKind qos = QosKind::kData) {
    return DeclareOutput<T>(topic, topic, qos);
  }
  void EveryStep() { RunEveryStep(); }

  std::function<void(const StepContext&)> act;

  int64_t Step(const StepContext& ctx) override {
    for (auto& c : collectors_) c->Pull();
    if (act) act(ctx);
    return ctx.t_ns + period_ns_;
  }

 private:
  struct CollectorBase {
    virtual ~CollectorBase() = default;
    virtual void Pull() = 0;
  };
  template <class T>
  struct Collector final : CollectorBase {
    Input<T>* in = nullptr;
    std::vector<T> samples;
    void Pull() override { samples.insert(samples.end(), in->samples().begin(), in->samples().end()); }
  };
  int64_t period_ns_;
  std::vector<std::unique_ptr<CollectorBase>> collectors_;
};

// Adds the probe's entry to the scenario after `after` (the node it runs after in the execution order;
// "" = first, "*" = last).
void AddProbe(Scenario& sc, const std::string& after) {
  NodeSpec probe;
  probe.name = "probe";
  probe.kind = "probe";
  probe.process = "probe";
  probe.config = YAML::Node(YAML::NodeType::Map);
  auto at = sc.nodes.begin();
  if (after == "*") {
    at = sc.nodes.end();
  } else if (!after.empty()) {
    while (at != sc.nodes.end() && at->name != after) ++at;
    EXPECT_NE(at, sc.nodes.end()) << after;
    ++at;
  }
  sc.nodes.insert(at, probe);
}

// Keeps only the nodes of these kinds (the probe stands in for the others).
void KeepKinds(Scenario& sc, const std::set<std::string>& kinds) {
  std::vector<NodeSpec> kept;
  for (const auto& n : sc.nodes) {
    if (kinds.count(n.kind)) kept.push_back(n);
  }
  sc.nodes = kept;
}

// A scenario written to a temporary file and loaded, with the probe's entry after `probe_after`.
Scenario Load(const std::string& yaml, const std::string& probe_after) {
  static int n = 0;
  const std::string dir = ::testing::TempDir() + "/satsim-kind-nodes-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/s" + std::to_string(++n) + ".yaml";
  std::ofstream(path) << yaml;
  Scenario sc = LoadScenario(path);
  AddProbe(sc, probe_after);
  return sc;
}

// Runs the scenario in process: every node built from its entry, the probe standing in at its place.
struct Run {
  std::unique_ptr<InProcessBus> bus = std::make_unique<InProcessBus>();
  std::unique_ptr<Host> host;
  int rc = -1;
  const nlohmann::json& Metrics(const std::string& node) const { return host->reports().at(node).metrics; }
};
std::unique_ptr<Run> Start(const Scenario& sc, std::unique_ptr<Probe> probe) {
  auto run = std::make_unique<Run>();
  std::vector<std::unique_ptr<Node>> nodes;
  std::set<std::string> local;
  for (const auto& spec : sc.nodes) {
    local.insert(spec.name);
    if (spec.name == "probe") {
      nodes.push_back(std::move(probe));
    } else {
      nodes.push_back(nodes::MakeNode(spec, sc));
    }
  }
  run->host = std::make_unique<Host>(sc, std::move(nodes), local, *run->bus, HostOptions{"test", ""});
  run->rc = run->host->Run();
  return run;
}

Vector3d V(const double* a) { return Vector3d(a[0], a[1], a[2]); }

const char* kLeoPlant = R"(
  - name: plant
    kind: plant
    max_step_s: 1
    orbit: {altitude_km: 720, inclination_deg: 98.26, raan_deg: 10, true_anomaly_deg: 90}
    attitude: {inertia_diag_kgm2: [812, 587, 910], q_NB: [1, 0, 0, 0], w_NB_B_degps: [0, 0, 0]}
    models: {gravity_gradient: false, magnetic_torque: false}
)";

std::string Header(const std::string& name, double duration_s, int spacecraft_id = 7) {
  return "scenario:\n  name: " + name + "\n  epoch_utc: 2026-03-20T12:00:00Z\n  duration_s: " + std::to_string(duration_s) +
         "\n  spacecraft_id: " + std::to_string(spacecraft_id) + "\nnodes:";
}

// ------------------------------------------------------------------------------------ fsw_safe_mode
// The safe-mode FSW fed by the probe: a GNSS fix whose attitude turns at 1 deg/s about body z (Earth-
// fixed), a constant field along body x. The node must estimate that rate, stay in rate damping, and
// command every T_u a dipole within the limit whose torque m x B opposes the rate.
TEST(KindSafeMode, EstimatesTheRateFromTheFixesAndDampsItEveryTu) {
  const Scenario sc = Load(Header("kind_safe_mode", 120) + kLeoPlant + R"(
  - name: fsw
    kind: fsw_safe_mode
    T_u_s: 16
    l_max_Am2: 50
)", "plant");
  const double w = 1.0 * kDeg;
  const Vector3d b_B(30e-6, 0, 0);
  auto probe = std::make_unique<Probe>(7, kSecond);
  auto& gnss = probe->Write<msg::GnssMeasurement>(topics::kGnssMeas);
  auto& mag = probe->Write<msg::MagnetometerMeasurement>(topics::kMagnetometerMeas);
  const auto& cmds = probe->Read<msg::MagnetorquerCommand>(topics::kMtbCommand, QosKind::kCommand);
  const auto& status = probe->Read<msg::FswStatus>(topics::kFswStatus);
  probe->act = [&](const StepContext& ctx) {
    msg::GnssMeasurement g;
    const double r = 7.1e6, th = ctx.t() * 1e-3;   // any slow path over the equator, Earth-fixed
    g.p_EB_E() = {r * std::cos(th), r * std::sin(th), 1e5};
    g.v_EB_E() = {-r * 1e-3 * std::sin(th), r * 1e-3 * std::cos(th), 0};
    const Eigen::Quaterniond q_EB(Eigen::AngleAxisd(w * ctx.t(), Vector3d::UnitZ()));
    g.q_EB() = {q_EB.w(), q_EB.x(), q_EB.y(), q_EB.z()};
    g.fix_time_ns(ctx.t_ns);
    g.valid(true);
    gnss.Write(g);
    msg::MagnetometerMeasurement m;
    m.b_meas_B() = {b_B.x(), b_B.y(), b_B.z()};
    m.valid(true);
    mag.Write(m);
  };
  auto run = Start(sc, std::move(probe));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  // One status per FSW period (1 s) from step 1 on (the probe's samples of step k are read at k + 1).
  ASSERT_GE(status.size(), 118u);
  const msg::FswStatus& last = status.back();
  EXPECT_EQ(last.stage(), 0) << "1 deg/s is above the 0.1 deg/s threshold: rate damping goes on";
  EXPECT_EQ(last.spacecraft_id(), 7);
  EXPECT_EQ(last.measurements_received(), 2 * (status.size()));   // a fix and a field sample per step
  // w_NB_B = w_EB_B + w_NE_B: 1 deg/s about z, plus the Earth's rate (7.3e-5 rad/s about N's z).
  EXPECT_NEAR(last.w_est_B()[2], w, 1e-4);
  EXPECT_NEAR(std::hypot(last.w_est_B()[0], last.w_est_B()[1]), 0.0, 1e-4);
  EXPECT_NEAR(last.b_est_B()[0], b_B.x(), 1e-12);
  // A command every T_u = 16 s from the first control step: t = 0, 16, ..., 112 s.
  ASSERT_EQ(cmds.size(), 8u);
  for (size_t i = 0; i < cmds.size(); ++i) {
    const msg::MagnetorquerCommand& c = cmds[i];
    EXPECT_DOUBLE_EQ(c.hold(), 16.0);
    if (i > 0) {
      EXPECT_EQ(c.header().sim_time_ns() - cmds[i - 1].header().sim_time_ns(), 16 * kSecond);
    }
    const Vector3d m = V(c.m_cmd_B().data());
    for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(m[k]), 50.0 + 1e-9);
    if (i == 0) continue;   // (no rate estimate over a full window yet: no dipole)
    EXPECT_GT(m.norm(), 0.0);
    EXPECT_LT(m.cross(b_B).z(), 0.0) << "the torque must oppose the rate about z";
  }
}

// ------------------------------------------------------------------------------------ fsw_monitor
// The monitoring FSW fed a field that turns at a known rate about body z: it reports the field and the
// rate perpendicular to it, and counts every sample.
TEST(KindFswMonitor, ReportsTheFieldAndTheRateOfATurningField) {
  const Scenario sc = Load(Header("kind_fsw_monitor", 60) + kLeoPlant + R"(
  - name: fsw
    kind: fsw_monitor
)", "plant");
  const double w = 2.0 * kDeg;
  auto probe = std::make_unique<Probe>(7, kSecond);
  auto& mag = probe->Write<msg::MagnetometerMeasurement>(topics::kMagnetometerMeas);
  const auto& status = probe->Read<msg::FswStatus>(topics::kFswStatus);
  probe->act = [&](const StepContext& ctx) {
    // The body turns at +w about z: a fixed field seen in B turns at -w.
    const Vector3d b = Eigen::AngleAxisd(-w * ctx.t(), Vector3d::UnitZ()) * Vector3d(25e-6, 0, 10e-6);
    msg::MagnetometerMeasurement m;
    m.b_meas_B() = {b.x(), b.y(), b.z()};
    m.valid(ctx.step != 30);   // one invalid sample: counted, not used
    mag.Write(m);
  };
  auto run = Start(sc, std::move(probe));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  ASSERT_GE(status.size(), 59u);
  const msg::FswStatus& last = status.back();
  EXPECT_EQ(last.mode(), msg::FSW_MONITOR);
  EXPECT_EQ(last.measurements_received(), status.size());
  const Vector3d b_last = Eigen::AngleAxisd(-w * (last.header().sim_time_ns() * 1e-9), Vector3d::UnitZ()) *
                          Vector3d(25e-6, 0, 10e-6);
  EXPECT_LT((V(last.b_est_B().data()) - b_last).norm(), 1e-6);
  // Only the part of the rate perpendicular to the field is observable: w z-hat minus its part along b.
  const Vector3d u = b_last.normalized();
  const Vector3d w_perp = w * Vector3d::UnitZ() - (w * u.z()) * u;
  EXPECT_LT((V(last.w_est_B().data()) - w_perp).norm(), 0.02 * w);
  // (the status of the last step is written after the probe's last read)
  EXPECT_NEAR(run->Metrics("fsw")["fsw_measurements_received"].get<double>(), status.size(), 1.0);
}

// ------------------------------------------------------------------------------------ fsw_cmg_slew
// Paper 001's controller fed a star tracker that sees the attitude the plant has: during the planned
// slew it commands gimbal rates within its limit at its period, and the commands are what turns the
// body (the plant's momentum about the slew axis changes sign with them).
TEST(KindCmgSlew, CommandsBoundedGimbalRatesAtItsPeriodDuringTheSlew) {
  Scenario sc = LoadScenario(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios/cmg_roll30.yaml");
  AddProbe(sc, "*");
  sc.duration_ns = 6 * kSecond;
  const NodeSpec* fsw = nullptr;
  for (const auto& n : sc.nodes) fsw = n.kind == "fsw_cmg_slew" ? &n : fsw;
  ASSERT_NE(fsw, nullptr);
  const double period_s = fsw->config["period_s"] ? fsw->config["period_s"].as<double>() : 0.05;
  const double max_rate_degps = fsw->config["max_gimbal_rate_degps"] ? fsw->config["max_gimbal_rate_degps"].as<double>() : 60;
  auto p = std::make_unique<Probe>(sc.spacecraft_id, kSecond);
  const auto& cmds = p->Read<msg::CmgCommand>(topics::kCmgCommand, QosKind::kCommand);
  const auto& status = p->Read<msg::FswStatus>(topics::kFswStatus);
  auto run = Start(sc, std::move(p));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  // One command per control period over the 6 s (the last period's command may fall at the end).
  const double expected = 6.0 / period_s;
  EXPECT_NEAR(static_cast<double>(cmds.size()), expected, 2.0);
  EXPECT_NEAR(static_cast<double>(status.size()), expected, 2.0);
  double max_seen = 0;
  bool moving_after_start = false;
  for (const auto& c : cmds) {
    EXPECT_EQ(c.gimbal_rate_cmd().size(), 4u);
    for (double r : c.gimbal_rate_cmd()) {
      EXPECT_TRUE(std::isfinite(r));
      max_seen = std::max(max_seen, std::abs(r));
      if (c.header().sim_time_ns() > 2 * kSecond && std::abs(r) > 1e-4) moving_after_start = true;
    }
  }
  EXPECT_LE(max_seen, max_rate_degps * kDeg * (1 + 1e-9));
  EXPECT_TRUE(moving_after_start) << "the slew starts at 1 s: the gimbals must move";
}

// --------------------------------------------------------------------------------------- fsw_orbit
// Paper 002's on-board executive fed telecommands by the probe (standing in for the ground): a valid
// one is acknowledged and executed at its time, a corrupted, an out-of-range and a stale one are
// refused with a reason naming the field; the telemetry carries the fix converted to the inertial frame.
TEST(KindOrbitFsw, AcknowledgesExecutesAndRefusesTelecommandsAndDownlinksTheInertialOrbit) {
  const Scenario sc = Load(Header("kind_orbit_fsw", 40) + kLeoPlant + R"(
  - name: fsw
    kind: fsw_orbit
    telemetry_period_s: 10
)", "plant");
  auto probe = std::make_unique<Probe>(7, kSecond);
  probe->EveryStep();
  auto& tc = probe->Write<msg::Telecommand>(topics::kTelecommand, QosKind::kCommand);
  auto& gnss = probe->Write<msg::GnssMeasurement>(topics::kGnssMeas);
  const auto& acks = probe->Read<msg::TelecommandAck>(topics::kTelecommandAck, QosKind::kCommand);
  const auto& tm = probe->Read<msg::FswTelemetry>(topics::kFswTelemetry);
  const auto& env = probe->Read<msg::Environment>(topics::kEnvironment);
  const Vector3d p_E(4.0e6, 5.0e6, 2.0e6), v_E(-1000, 500, 7000);
  auto send = [&](uint32_t seq, link::TcCommand cmd, int64_t exec_ns, std::vector<double> args, bool corrupt) {
    link::TcFrame fr{seq, static_cast<int32_t>(cmd), exec_ns, args, 0};
    fr.crc32 = link::TelecommandCrc32(fr) ^ (corrupt ? 1u : 0u);
    msg::Telecommand t;
    t.sequence_number(fr.sequence_number);
    t.command(static_cast<msg::TelecommandId>(fr.command));
    t.exec_time_ns(fr.exec_time_ns);
    for (double a : args) t.args().push_back(a);
    t.crc32(fr.crc32);
    tc.Write(t);
  };
  probe->act = [&](const StepContext& ctx) {
    msg::GnssMeasurement g;
    g.p_EB_E() = {p_E.x(), p_E.y(), p_E.z()};
    g.v_EB_E() = {v_E.x(), v_E.y(), v_E.z()};
    g.q_EB() = {1, 0, 0, 0};
    g.fix_time_ns(ctx.t_ns);
    g.valid(true);
    gnss.Write(g);
    if (ctx.step == 2) {
      send(1, link::TcCommand::kNoop, 20 * kSecond, {}, false);
      send(2, link::TcCommand::kNoop, 21 * kSecond, {}, true);                         // CRC broken
      send(3, link::TcCommand::kThrusterOn, 22 * kSecond, {-5.0, 1.0}, false);         // duration < 0
      send(1, link::TcCommand::kNoop, 23 * kSecond, {}, false);                         // number not above 1
    }
  };
  auto run = Start(sc, std::move(probe));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  std::map<uint32_t, std::vector<msg::TelecommandAck>> by_seq;
  for (const auto& a : acks) by_seq[a.sequence_number()].push_back(a);
  ASSERT_EQ(by_seq[1].size(), 3u);   // ACK, the duplicate's NACK, then the execution report
  EXPECT_TRUE(by_seq[1][0].accepted());
  EXPECT_FALSE(by_seq[1][0].executed());
  ASSERT_EQ(by_seq[2].size(), 1u);
  EXPECT_FALSE(by_seq[2][0].accepted());
  EXPECT_NE(by_seq[2][0].reason().to_string().find("crc"), std::string::npos) << by_seq[2][0].reason().to_string();
  ASSERT_EQ(by_seq[3].size(), 1u);
  EXPECT_FALSE(by_seq[3][0].accepted());
  EXPECT_NE(by_seq[3][0].reason().to_string().find("args[0]"), std::string::npos) << by_seq[3][0].reason().to_string();
  bool refused_again = false, executed = false;
  for (const auto& a : by_seq[1]) {
    refused_again = refused_again || (!a.accepted() && a.reason().to_string().find("sequence_number") != std::string::npos);
    if (a.executed()) {
      executed = true;
      EXPECT_EQ(a.header().sim_time_ns(), 20 * kSecond);
    }
  }
  EXPECT_TRUE(refused_again);
  EXPECT_TRUE(executed);
  // The downlinked orbit: the fix rotated from E to N by the plant's Greenwich angle at that step.
  ASSERT_FALSE(tm.empty());
  const msg::FswTelemetry& last = tm.back();
  std::map<std::string, double> pts;
  for (const auto& pt : last.points()) pts[pt.name().to_string()] = pt.value();
  ASSERT_TRUE(pts.count("p_NB_N[0]") && pts.count("fix_valid"));
  EXPECT_EQ(pts["fix_valid"], 1.0);
  double gmst = std::nan("");
  for (const auto& e : env) {
    if (e.header().sim_time_ns() == last.header().sim_time_ns()) gmst = e.gmst();
  }
  ASSERT_TRUE(std::isfinite(gmst));
  const Vector3d p_N = Eigen::AngleAxisd(gmst, Vector3d::UnitZ()) * p_E;
  EXPECT_LT((Vector3d(pts["p_NB_N[0]"], pts["p_NB_N[1]"], pts["p_NB_N[2]"]) - p_N).norm(), 1e-3);
}

// ---------------------------------------------------------------------------------- ground_station
namespace {
// The orbit FSW's downlink of a true state: the orbit points the ground station plans from.
msg::FswTelemetry OrbitTelemetry(const msg::PlantTruth& s) {
  msg::FswTelemetry t;
  const char* names[] = {"p_NB_N[0]", "p_NB_N[1]", "p_NB_N[2]", "v_NB_N[0]", "v_NB_N[1]", "v_NB_N[2]"};
  for (int i = 0; i < 6; ++i) {
    msg::TelemetryPoint pt;
    pt.name(names[i]);
    pt.value(i < 3 ? s.p_NB_N()[i] : s.v_NB_N()[i - 3]);
    t.points().push_back(pt);
  }
  msg::TelemetryPoint fix;
  fix.name("fix_valid");
  fix.value(1);
  t.points().push_back(fix);
  return t;
}
}  // namespace

// The ground station fed the orbit by the probe (standing in for the FSW's downlink): it plans at the
// start of the cycle, uplinks the plan's telecommands numbered from first_sequence with valid CRCs,
// relays an operator's telecommand verbatim, and numbers its next plan above what it relayed.
TEST(KindGroundStation, PlansUplinksWithValidFramesAndRelaysTheOperator) {
  const std::string file = std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios/molniya_maintenance.yaml";
  Scenario sc = LoadScenario(file);
  KeepKinds(sc, {"plant", "ground_station", "thruster"});
  AddProbe(sc, "plant");   // after the plant, before the ground
  sc.duration_ns = 7200 * kSecond;
  auto p = std::make_unique<Probe>(sc.spacecraft_id, 600 * kSecond);
  auto& tm = p->Write<msg::FswTelemetry>(topics::kFswTelemetry);
  auto& uplink = p->Write<msg::Telecommand>(topics::kGroundUplink, QosKind::kCommand);
  auto& acks = p->Write<msg::TelecommandAck>(topics::kTelecommandAck, QosKind::kCommand);
  const auto& truth = p->Read<msg::PlantTruth>(topics::kPlantTruth);
  const auto& tcs = p->Read<msg::Telecommand>(topics::kTelecommand, QosKind::kCommand);
  const auto& plans = p->Read<msg::CorrectionPlan>(topics::kCorrectionPlan, QosKind::kState);
  msg::Telecommand op;
  p->act = [&](const StepContext& ctx) {
    if (!truth.empty()) tm.Write(OrbitTelemetry(truth.back()));
    if (ctx.t_ns == 1200 * kSecond) {
      link::TcFrame fr{5000, static_cast<int32_t>(link::TcCommand::kNoop), 4000 * kSecond, {}, 0};
      fr.crc32 = link::TelecommandCrc32(fr);
      op.sequence_number(fr.sequence_number);
      op.command(msg::TC_NOOP);
      op.exec_time_ns(fr.exec_time_ns);
      op.crc32(fr.crc32);
      uplink.Write(op);
      msg::TelecommandAck nack;
      nack.sequence_number(1);
      nack.accepted(false);
      nack.reason("test");
      acks.Write(nack);
    }
  };
  auto run = Start(sc, std::move(p));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  // The probe runs after the plant and before the ground: the orbit is downlinked at t = 0, and the
  // cycle is planned then.
  const auto& m = run->Metrics("ground");
  EXPECT_EQ(m["ground_telecommands_relayed"], 1);
  EXPECT_EQ(m["ground_nacks"], 1);
  // Every uplinked frame carries a CRC the flight software will accept; the relayed one is verbatim.
  bool relayed = false;
  uint32_t last_seq = 0;
  for (const auto& t : tcs) {
    link::TcFrame fr{t.sequence_number(), static_cast<int32_t>(t.command()), t.exec_time_ns(),
                     std::vector<double>(t.args().begin(), t.args().end()), t.crc32()};
    EXPECT_EQ(link::TelecommandCrc32(fr), t.crc32()) << "#" << t.sequence_number();
    EXPECT_GT(t.sequence_number(), last_seq) << "numbers strictly increase";
    last_seq = t.sequence_number();
    if (t.sequence_number() == 5000) {
      relayed = true;
      EXPECT_EQ(t.exec_time_ns(), op.exec_time_ns());
      EXPECT_EQ(t.command(), msg::TC_NOOP);
    }
  }
  EXPECT_TRUE(relayed);
  // A plan's telecommands are on the uplink, in its order.
  for (const auto& plan : plans) {
    EXPECT_EQ(plan.spacecraft_id(), sc.spacecraft_id);
    for (const auto& c : plan.commands()) {
      bool found = false;
      for (const auto& t : tcs) found = found || (t.exec_time_ns() == c.exec_time_ns() && t.command() == c.command());
      EXPECT_TRUE(found) << "planned command at " << c.exec_time_ns() << " ns not uplinked";
    }
  }
  EXPECT_EQ(m["ground_plans"], plans.size());
  EXPECT_EQ(m["ground_plans"], 1);
  ASSERT_FALSE(tcs.empty());
  if (!plans.empty() && !plans[0].commands().empty()) {
    EXPECT_EQ(tcs.front().sequence_number(), 1u) << "first_sequence defaults to 1";
  }
}

// A ground station that is a place (docs/ground.md): molniya_maintenance's spacecraft seen from a site
// near Moscow for two days, the probe downlinking the true orbit every 10 min and an operator's
// telecommand relayed at t = 20 min, when the spacecraft is below the mask. Against the truth's geometry
// (site.h, itself checked against closed forms): every contact is acquired only above the mask, the
// relayed telecommand waits for the first acquired contact, telemetry is heard exactly in the contacts.
// Immediate delivery (satsim/ground/uplink/immediate): asked at t = 20 min it is refused, naming the first
// contact; asked within that contact it goes up at once. The station says each decision on .../status.
TEST(KindGroundStation, APlaceHearsAndUplinksOnlyInContactsTheTruthAllows) {
  const std::string file = std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios/molniya_maintenance.yaml";
  Scenario sc = LoadScenario(file);
  KeepKinds(sc, {"plant", "ground_station", "thruster"});
  AddProbe(sc, "plant");
  sc.duration_ns = 2 * 86400 * kSecond;
  ground::GroundSite site{55.9, 38.0, 150, 10};
  for (auto& n : sc.nodes) {
    if (n.kind != "ground_station") continue;
    n.config["planner"] = "none";
    n.config["site"]["latitude_deg"] = site.latitude_deg;
    n.config["site"]["longitude_deg"] = site.longitude_deg;
    n.config["site"]["height_m"] = site.height_m;
    n.config["site"]["elevation_mask_deg"] = site.elevation_mask_deg;
    n.config["schedule"]["min_contact_s"] = 1800;
    n.config["schedule"]["sample_s"] = 300;
    n.config["operator_poll_s"] = 600;   // (else it reads the operator first at the contact's start)
  }
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc(sc.epoch_utc);
  auto p = std::make_unique<Probe>(sc.spacecraft_id, 600 * kSecond);
  auto& tm = p->Write<msg::FswTelemetry>(topics::kFswTelemetry);
  auto& uplink = p->Write<msg::Telecommand>(topics::kGroundUplink, QosKind::kCommand);
  auto& immediate = p->Write<msg::Telecommand>(topics::kGroundUplinkImmediate, QosKind::kCommand);
  const auto& truth = p->Read<msg::PlantTruth>(topics::kPlantTruth);
  const auto& tcs = p->Read<msg::Telecommand>(topics::kTelecommand, QosKind::kCommand);
  const auto& contacts = p->Read<msg::GroundContact>(topics::kGroundContact);
  const auto& statuses = p->Read<msg::UplinkStatus>(topics::kGroundUplinkStatus, QosKind::kCommand);
  std::vector<int64_t> tm_times;
  bool below_at_relay = false;
  int64_t immediate_in_contact_ns = -1;
  const auto noop = [](uint32_t sequence) {
    link::TcFrame fr{sequence, static_cast<int32_t>(link::TcCommand::kNoop), 40 * 3600 * kSecond, {}, 0};
    fr.crc32 = link::TelecommandCrc32(fr);
    msg::Telecommand op;
    op.sequence_number(fr.sequence_number);
    op.command(msg::TC_NOOP);
    op.exec_time_ns(fr.exec_time_ns);
    op.crc32(fr.crc32);
    return op;
  };
  p->act = [&](const StepContext& ctx) {
    if (truth.empty() || ctx.t_ns % (600 * kSecond) != 0) return;
    const auto& s = truth.back();
    tm.Write(OrbitTelemetry(s));
    tm_times.push_back(ctx.t_ns);
    if (ctx.t_ns == 1200 * kSecond) {
      below_at_relay = ground::LookAnglesOf(site, epoch.Gmst(ctx.t_ns), V(s.p_NB_N().data())).elevation < 10 * kDeg;
      uplink.Write(noop(77));
      immediate.Write(noop(78));
    }
    // Within the first acquired contact (the probe heard its start): immediate again.
    const bool acquired = std::any_of(contacts.begin(), contacts.end(), [](const msg::GroundContact& c) {
      return c.event() == msg::CONTACT_ACQUIRED;
    });
    if (acquired && immediate_in_contact_ns < 0) {
      immediate.Write(noop(79));
      immediate_in_contact_ns = ctx.t_ns;
    }
  };
  auto run = Start(sc, std::move(p));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  ASSERT_TRUE(below_at_relay) << "the case needs the relay outside any contact";
  // The true elevation at a time the probe saw (the plant's truth of that step).
  auto true_elevation = [&](int64_t t_ns) {
    for (const auto& s : truth) {
      if (s.header().sim_time_ns() == t_ns) return ground::LookAnglesOf(site, epoch.Gmst(t_ns), V(s.p_NB_N().data())).elevation;
    }
    ADD_FAILURE() << "no truth at t = " << t_ns * 1e-9;
    return 0.0;
  };
  std::vector<std::pair<int64_t, int64_t>> up;   // acquired .. ended
  int windows = 0, scheduled = 0;
  for (const auto& c : contacts) {
    const int64_t t = c.header().sim_time_ns();
    if (c.event() == msg::CONTACT_WINDOW) ++windows;
    if (c.event() == msg::CONTACT_SCHEDULED) {
      ++scheduled;
      // Predicted from the downlinked (here: true) orbit: above the mask at its start, by the guard's margin.
      EXPECT_GT(c.elevation(), 10 * kDeg) << "scheduled contact " << c.contact_id();
      EXPECT_GT(c.range(), 1e6);
    }
    if (c.event() == msg::CONTACT_ACQUIRED) {
      EXPECT_GT(c.range(), 1e6);
    }
    if (c.event() == msg::CONTACT_ACQUIRED) {
      EXPECT_GE(true_elevation(t), 10 * kDeg) << "acquired below the mask at t = " << t * 1e-9;
      EXPECT_EQ(t, c.start_ns());
      up.push_back({t, -1});
    }
    if (c.event() == msg::CONTACT_MISSED) {
      EXPECT_LT(true_elevation(t), 10 * kDeg);
    }
    if (c.event() == msg::CONTACT_ENDED) {
      ASSERT_FALSE(up.empty());
      EXPECT_EQ(t, c.end_ns());
      EXPECT_GE(true_elevation(t), 10 * kDeg) << "ended in view";
      up.back().second = t;
    }
    EXPECT_NE(c.event(), msg::CONTACT_LOST) << "a contact scheduled from the true orbit is not lost";
  }
  // One pass over the northern apogee a day, visible for hours: two contacts in two days.
  EXPECT_GE(windows, 2);
  ASSERT_GE(up.size(), 2u);
  EXPECT_EQ(static_cast<int>(up.size()), scheduled);
  // The relayed telecommand goes up at the first contact, not before; nothing goes up outside a contact.
  // The immediate one asked out of contact never goes up; the one asked in contact goes up in that contact.
  ASSERT_EQ(tcs.size(), 2u);
  EXPECT_EQ(tcs[0].sequence_number(), 77u);
  EXPECT_EQ(tcs[0].header().sim_time_ns(), up[0].first);
  EXPECT_EQ(tcs[1].sequence_number(), 79u);
  EXPECT_GE(tcs[1].header().sim_time_ns(), immediate_in_contact_ns);
  EXPECT_LT(tcs[1].header().sim_time_ns(), up[0].second);
  // What the station said of each: 77 queued for the first contact, then sent at it; 78 refused naming it;
  // 79 sent at once.
  std::vector<std::string> said;
  for (const auto& u : statuses) {
    said.push_back(std::to_string(u.sequence_number()) + " " + std::to_string(static_cast<int>(u.disposition())));
    if (u.disposition() == msg::UPLINK_QUEUED || u.disposition() == msg::UPLINK_REFUSED) {
      EXPECT_EQ(u.next_contact_ns(), up[0].first) << u.sequence_number();
      EXPECT_GE(u.header().sim_time_ns(), 1200 * kSecond);   // (at the station's first step after the probe's)
      EXPECT_LT(u.header().sim_time_ns(), up[0].first);
    }
    if (u.disposition() == msg::UPLINK_REFUSED) {
      EXPECT_NE(u.reason().to_string().find("is not in contact at t = "), std::string::npos) << u.reason();
      EXPECT_NE(u.reason().to_string().find("(its next contact starts at t = "), std::string::npos) << u.reason();
    }
    if (u.disposition() == msg::UPLINK_SENT) {
      EXPECT_EQ(u.header().sim_time_ns(), u.sequence_number() == 77 ? tcs[0].header().sim_time_ns() : tcs[1].header().sim_time_ns());
    }
  }
  EXPECT_EQ(said, (std::vector<std::string>{"77 0", "78 2", "77 1", "79 1"}));
  // Telemetry heard: exactly the frames written within a contact.
  int expected_heard = 0;
  for (int64_t t : tm_times) {
    for (const auto& [a, b] : up) expected_heard += (a <= t && t <= b) ? 1 : 0;
  }
  const auto& m = run->Metrics("ground");
  EXPECT_GT(expected_heard, 0);
  EXPECT_EQ(m["ground_telemetry_heard"], expected_heard);
  EXPECT_EQ(m["ground_telemetry_unheard"], static_cast<int>(tm_times.size()) - expected_heard);
  EXPECT_EQ(m["contacts"], up.size());
  EXPECT_EQ(m["ground_telecommands_relayed"], 2);
  EXPECT_EQ(m["ground_telecommands_refused_not_in_contact"], 1);
}

// ----------------------------------------------------------------------------- safe_mode_evaluator
// The truth-side evaluator of paper 000 on a body held still with the panels parked: the panel normal is
// body y = N's y, so phi_sp is the angle between N's y and the Sun, which the ephemeris gives; a dipole
// held outside rate damping while not fully sunlit is a violation, counted at each evaluation.
TEST(KindSafeModeEvaluator, PhiSpOfAStillBodyIsTheSunsAngleToItsPanelNormal) {
  const Scenario sc = Load(Header("kind_safe_mode_evaluator", 4000) + kLeoPlant + R"(
  - name: evaluator
    kind: safe_mode_evaluator
    period_s: 10
)", "plant");
  auto probe = std::make_unique<Probe>(7, 10 * kSecond);
  auto& mtb = probe->Write<msg::MagnetorquerActuation>(topics::kMtbActuation);
  auto& fsw = probe->Write<msg::FswStatus>(topics::kFswStatus);
  const auto& env = probe->Read<msg::Environment>(topics::kEnvironment);
  probe->act = [&](const StepContext&) {
    msg::MagnetorquerActuation a;
    a.m_B() = {1, 0, 0};   // (the plant has no magnetic torque: the body stays still)
    mtb.Write(a);
    msg::FswStatus s;
    s.stage(1);
    fsw.Write(s);
  };
  auto run = Start(sc, std::move(probe));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  const auto& m = run->Metrics("evaluator");
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc(sc.epoch_utc);
  const Vector3d s0 = astro::SunPositionN(epoch, 0).normalized();
  const double phi_deg = std::acos(s0.y()) / kDeg;
  // From a quarter past the ascending node, for 2/3 of a period: no node, one orbit.
  ASSERT_EQ(m["phi_sp_deg_orbit_mean"].size(), 1u);
  EXPECT_NEAR(m["phi_sp_deg_orbit_mean"][0].get<double>(), phi_deg, 0.05);   // the Sun moves 0.05 deg in 4000 s
  EXPECT_NEAR(m["phi_sp_deg_orbit_max"][0].get<double>(), phi_deg, 0.1);
  EXPECT_EQ(m["gamma_deg"], 0.0);
  // Violations: the evaluations (every 10 s, from the second: the dipole arrives then) in shadow.
  int in_shadow = 0;
  for (const auto& e : env) {
    const int64_t t = e.header().sim_time_ns();
    if (t % (10 * kSecond) == 0 && t >= 10 * kSecond && e.sunlit_fraction() < 1.0) ++in_shadow;
  }
  EXPECT_GT(in_shadow, 60) << "a 720 km orbit spends a third of its period in the Earth's shadow";
  EXPECT_NEAR(m["sunlit_only_violations"].get<double>(), in_shadow, 1.0);
}

// ------------------------------------------------------------------------------ cmg_slew_evaluator
// The slew evaluator against the truth the probe saw: its final attitude is the plant's last one, its
// largest body rate is the largest the plant had.
TEST(KindCmgSlewEvaluator, FiguresAgreeWithThePlantsTruth) {
  Scenario sc = LoadScenario(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios/cmg_roll30.yaml");
  AddProbe(sc, "*");
  std::string evaluator;
  for (const auto& n : sc.nodes) evaluator = n.kind == "cmg_slew_evaluator" ? n.name : evaluator;
  ASSERT_FALSE(evaluator.empty());
  auto p = std::make_unique<Probe>(sc.spacecraft_id, kSecond / 20);
  p->EveryStep();
  const auto& truth = p->Read<msg::PlantTruth>(topics::kPlantTruth);
  auto run = Start(sc, std::move(p));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  const auto& m = run->Metrics(evaluator);
  ASSERT_FALSE(truth.empty());
  // The evaluator reports the attitude and rate relative to paper 001's orbital frame L.
  auto relative_to_L = [](const msg::PlantTruth& t, Vector3d* w_LB_B) {
    Vector3d w_NL_L;
    const Eigen::Quaterniond q_NL = fsw::OrbitalFrameL(V(t.p_NB_N().data()), V(t.v_NB_N().data()), &w_NL_L);
    const Eigen::Quaterniond q_NB(t.q_NB()[0], t.q_NB()[1], t.q_NB()[2], t.q_NB()[3]);
    const Eigen::Quaterniond q_LB = q_NL.conjugate() * q_NB;
    *w_LB_B = V(t.w_NB_B().data()) - q_LB.conjugate() * w_NL_L;
    return q_LB;
  };
  Vector3d w_LB_B;
  const Eigen::Quaterniond q = relative_to_L(truth.back(), &w_LB_B);
  const auto fq = m["final_q"];
  const double dot = q.w() * fq[0].get<double>() + q.x() * fq[1].get<double>() + q.y() * fq[2].get<double>() +
                     q.z() * fq[3].get<double>();
  EXPECT_NEAR(std::abs(dot), 1.0, 1e-9);
  EXPECT_NEAR(m["final_rate_degps"].get<double>(), w_LB_B.norm() / kDeg, 1e-9);
  double max_rate = 0;
  for (const auto& t : truth) {
    relative_to_L(t, &w_LB_B);
    max_rate = std::max(max_rate, w_LB_B.norm());
  }
  // (the evaluator samples at its period, the probe every step: its largest is at most the probe's)
  EXPECT_LE(m["max_body_rate_degps"].get<double>(), max_rate / kDeg * (1 + 1e-9));
  EXPECT_GE(m["max_body_rate_degps"].get<double>(), 0.98 * max_rate / kDeg);
  EXPECT_GT(m["slew_time_s"].get<double>(), 0.0);
}

// --------------------------------------------------------------------------- maintenance_evaluator
// Paper 002's truth-side evaluator over three revolutions of a Molniya orbit, with a burn the probe reports
// (a thruster status open from 7,200 s to 10,800 s, 1 N): its revolutions are the plant's ascending nodes,
// its perigee heights the osculating a (1 - e) - R at those nodes, one burn of 3,600 s whose velocity
// increment is F t / m (the plant's mass does not change: no real thruster), and its Sun checks, one per
// step of the burn, broken where the plant's attitude puts the Sun more than 90 deg - delta from +Y or
// more than psi from the X-Y plane (paper 002's limits, SunLimits), counted here from the truth: the
// initial attitude breaks them, a command halfway through the burn turns +Y to the Sun.
TEST(KindMaintenanceEvaluator, CountsRevolutionsPerigeesBurnsAndSunLimitsFromTheTruth) {
  Scenario sc = LoadScenario(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/scenarios/molniya_maintenance.yaml");
  KeepKinds(sc, {"plant", "maintenance_evaluator"});
  AddProbe(sc, "plant");
  sc.duration_ns = 3 * 43082LL * kSecond;   // three Molniya periods (11.97 h)
  std::string evaluator;
  for (auto& n : sc.nodes) {
    if (n.kind == "maintenance_evaluator") {
      evaluator = n.name;
      n.config["compare_with_library"] = false;
    }
  }
  auto p = std::make_unique<Probe>(sc.spacecraft_id, 600 * kSecond);
  p->EveryStep();
  const auto& events = p->Read<msg::OrbitEvent>(topics::kOrbitEvent);
  const auto& truth = p->Read<msg::PlantTruth>(topics::kPlantTruth);
  const auto& env = p->Read<msg::Environment>(topics::kEnvironment);
  auto& thruster = p->Write<msg::ThrusterStatus>(topics::kThrusterStatus);
  auto& attitude = p->Write<msg::AttitudeCommand>(topics::kAttitudeCommand);
  p->act = [&](const StepContext& ctx) {
    if (ctx.t_ns == 9000 * kSecond) {   // halfway: body +Y at the Sun (the plant takes it from the next step)
      const Eigen::Quaterniond q = Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitY(), V(env.back().u_sun_N().data()));
      msg::AttitudeCommand a;
      a.q_NB() = {q.w(), q.x(), q.y(), q.z()};
      attitude.Write(a);
    }
    if (ctx.t_ns != 7200 * kSecond && ctx.t_ns != 10800 * kSecond) return;
    msg::ThrusterStatus st;
    st.valve_open(ctx.t_ns == 7200 * kSecond);
    st.valves_open_mask(ctx.t_ns == 7200 * kSecond ? 1 : 0);
    st.thrust(1.0);
    thruster.Write(st);
  };
  auto run = Start(sc, std::move(p));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  const auto& m = run->Metrics(evaluator);
  int nodes_seen = 0;
  double hp_min_km = 1e30, hp_max_km = -1e30;
  for (const auto& e : events) {
    if (e.kind() != msg::EVENT_ASCENDING_NODE) continue;
    ++nodes_seen;
    const astro::OrbitalElements el = astro::CartesianToElements({V(e.p_NB_N().data()), V(e.v_NB_N().data())},
                                                                 constants::kEgm96_Mu);
    const double hp_km = (el.semi_major_axis * (1 - el.eccentricity) - constants::kWgs84_Re) * 1e-3;
    hp_min_km = std::min(hp_min_km, hp_km);
    hp_max_km = std::max(hp_max_km, hp_km);
  }
  ASSERT_GE(nodes_seen, 2);
  EXPECT_EQ(m["revolutions"], nodes_seen);
  EXPECT_NEAR(m["hp_min_km"].get<double>(), hp_min_km, 1e-9);
  EXPECT_NEAR(m["hp_max_km"].get<double>(), hp_max_km, 1e-9);
  EXPECT_EQ(m["burns"], 1);
  const double mass = truth.front().mass();
  EXPECT_NEAR(m["total_dv_mps"].get<double>(), 1.0 * 3600 / mass, 1e-9);
  // The Sun checks: one per step inside the burn, each with the attitude and Sun of the step that ends it.
  ASSERT_EQ(truth.size(), env.size());
  int checks = 0, broken = 0;
  const double delta = 0.0, psi = 30 * kDeg;   // molniya_maintenance.yaml leaves paper 002's limits
  for (size_t k = 1; k < truth.size(); ++k) {
    const int64_t t0 = truth[k - 1].header().sim_time_ns(), t1 = truth[k].header().sim_time_ns();
    if (t0 < 7200 * kSecond || t1 > 10800 * kSecond) continue;
    ++checks;
    const Eigen::Quaterniond q(truth[k].q_NB()[0], truth[k].q_NB()[1], truth[k].q_NB()[2], truth[k].q_NB()[3]);
    const Vector3d u = q.conjugate() * V(env[k].u_sun_N().data());
    const bool ok = std::acos(std::clamp(u.y(), -1.0, 1.0)) <= M_PI / 2 - delta && std::abs(std::asin(u.z())) <= psi;
    broken += !ok;
  }
  EXPECT_EQ(checks, 6);
  EXPECT_GT(broken, 0);          // with the initial attitude the Sun is behind -Y ...
  EXPECT_LT(broken, checks);     // ... and after the command it is on +Y
  EXPECT_EQ(m["sun_constraint_checks"], checks);
  EXPECT_EQ(m["sun_constraint_violations"], broken);
}

// ------------------------------------------------------------------------------- contact_evaluator
// The truth-side check of one antenna, fed by the probe with contact events and telecommands for the plant's
// spacecraft 7 (overhead the site at t = 0, below its horizon ten minutes later) and for a spacecraft 8
// that has no truth. The metrics below are counted by hand from this timeline:
//   t =  10 ACQUIRED 7 (in view)          t =  20 TC 7        t =  30 ACQUIRED 8: conflict 1, no truth: error 1
//   t =  40 TC 7 while 8 is up: conflict 2                    t =  50 ENDED 8 (20 s)   t = 60 ENDED 7 (50 s)
//   t =  70 MISSED 7 though in view: error 2                  t = 500 ACQUIRED 7 below the mask: error 3
//   t = 510 TC 7 below the mask: out of view 1                t = 520 LOST 7 (20 s)    t = 530 MISSED 7 (right)
TEST(KindContactEvaluator, CountsConflictsUplinksOutOfViewAndWrongContactsFromTheTimeline) {
  // The site under the spacecraft at t = 0 (geocentric latitude and longitude of the plant's start).
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc("2026-03-20T12:00:00Z");
  const astro::CartesianState c0 = astro::ElementsToCartesian(
      {constants::kWgs84_Re + 720e3, 0, 98.26 * kDeg, 10 * kDeg, 0, 90 * kDeg}, constants::kEgm96_Mu);
  const double lat_deg = std::asin(c0.p_NB_N.z() / c0.p_NB_N.norm()) / kDeg;
  const double lon_deg = std::remainder(std::atan2(c0.p_NB_N.y(), c0.p_NB_N.x()) - epoch.Gmst(0), 2 * M_PI) / kDeg;
  Scenario sc = Load(Header("kind_contact_evaluator", 600) + kLeoPlant + R"(
  - name: ground
    kind: ground_station
    site: {latitude_deg: )" + std::to_string(lat_deg) + ", longitude_deg: " + std::to_string(lon_deg) +
                         R"(, height_m: 0, elevation_mask_deg: 10}
  - name: evaluator
    kind: contact_evaluator
)", "plant");
  KeepKinds(sc, {"plant", "probe", "contact_evaluator"});   // the probe stands in for the station
  auto probe = std::make_unique<Probe>(0, 10 * kSecond);
  auto& contact = probe->Write<msg::GroundContact>(topics::kGroundContact);
  auto& tc = probe->Write<msg::Telecommand>(topics::kTelecommand, QosKind::kCommand);
  const auto& truth = probe->Read<msg::PlantTruth>(topics::kPlantTruth);
  probe->act = [&](const StepContext& ctx) {
    const int t = static_cast<int>(ctx.t_ns / kSecond);
    auto event = [&](uint16_t id, msg::ContactEvent e) {
      msg::GroundContact g;
      g.spacecraft_id(id);
      g.contact_id(static_cast<uint32_t>(t));
      g.event(e);
      contact.Write(g);
    };
    auto uplink = [&](uint16_t id) {
      msg::Telecommand f;
      f.spacecraft_id(id);
      f.sequence_number(static_cast<uint32_t>(t));
      tc.Write(f);
    };
    switch (t) {
      case 10: event(7, msg::CONTACT_ACQUIRED); break;
      case 20: uplink(7); break;
      case 30: event(8, msg::CONTACT_ACQUIRED); break;
      case 40: uplink(7); break;
      case 50: event(8, msg::CONTACT_ENDED); break;
      case 60: event(7, msg::CONTACT_ENDED); break;
      case 70: event(7, msg::CONTACT_MISSED); break;
      case 500: event(7, msg::CONTACT_ACQUIRED); break;
      case 510: uplink(7); break;
      case 520: event(7, msg::CONTACT_LOST); break;
      case 530: event(7, msg::CONTACT_MISSED); break;
      default: break;
    }
  };
  auto run = Start(sc, std::move(probe));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  // The timeline's premise, from the plant's truth: in view until t = 70 s, below the mask from 500 s.
  const ground::GroundSite site{lat_deg, lon_deg, 0, 10};
  for (const auto& x : truth) {
    const int64_t t = x.header().sim_time_ns();
    const double el = ground::LookAnglesOf(site, epoch.Gmst(t), V(x.p_NB_N().data())).elevation / kDeg;
    if (t <= 70 * kSecond) EXPECT_GT(el, 40.0) << t;
    if (t >= 500 * kSecond) EXPECT_LT(el, 10.0) << t;
  }
  const auto& m = run->Metrics("evaluator");
  EXPECT_EQ(m["antenna_conflicts"], 2);
  EXPECT_EQ(m["uplinks_checked"], 3);
  EXPECT_EQ(m["uplinks_out_of_view"], 1);
  EXPECT_EQ(m["contact_geometry_errors"], 3);
  EXPECT_EQ(m["contacts_checked"], 3);
  EXPECT_EQ(m["contact_time_s"], 90.0);
  EXPECT_EQ(m["contact_truth_missing"], 1);
}

// ------------------------------------------------------------------------------------------- replay
// A recording standing in for the nodes that wrote it: every selected sample comes out at its recorded
// sim time with its recorded values; a topic of a node not selected stays out.
std::vector<uint8_t> ToCdr(const msg::MagnetometerMeasurement& s) {
  eprosima::fastcdr::FastBuffer buffer;
  eprosima::fastcdr::Cdr out(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
  out.serialize_encapsulation();
  s.serialize(out);
  return std::vector<uint8_t>(buffer.getBuffer(), buffer.getBuffer() + out.getSerializedDataLength());
}

TEST(KindReplay, ReplaysTheSelectedNodesSamplesAtTheirRecordedTimes) {
  const std::string dir = ::testing::TempDir() + "/satsim-kind-replay-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  const std::string db = dir + "/run.db";
  {
    recorder::RecordingWriter w(db);
    recorder::TopicRow t;
    t.name = topics::kMagnetometerMeas;
    t.type_name = "satsim::msg::MagnetometerMeasurement";
    t.qos = "data";
    const int64_t mag = w.AddTopic(t);
    t.name = "satsim/dev/mag_b/meas";
    const int64_t mag_b = w.AddTopic(t);
    for (int i = 0; i < 10; ++i) {
      msg::MagnetometerMeasurement m;
      m.b_meas_B() = {1e-6 * i, -2e-6, 3e-6};
      m.valid(true);
      const auto bytes = ToCdr(m);
      w.Add(mag, i * kSecond, i, "magnetometer", 0, bytes.data(), bytes.size());
      w.Add(mag_b, i * kSecond, i, "magnetometer_b", 0, bytes.data(), bytes.size());   // not selected
    }
    w.Close();
  }
  Scenario sc = Load(Header("kind_replay", 20) + R"(
  - name: replay
    kind: replay
    file: run.db
    nodes: [magnetometer]
)", "replay");
  // (the scenario is in its own folder: the recording is named relative to the scenario file)
  std::filesystem::copy_file(db, std::filesystem::path(sc.file).parent_path() / "run.db",
                             std::filesystem::copy_options::overwrite_existing);
  auto probe = std::make_unique<Probe>(7, kSecond);
  const auto& got = probe->Read<msg::MagnetometerMeasurement>(topics::kMagnetometerMeas);
  const NodeDeclaration d = nodes::DeclareNode(sc.nodes[0], sc);
  ASSERT_EQ(d.ports.size(), 1u) << "one output per selected recorded topic";
  EXPECT_EQ(d.ports[0].topic, topics::kMagnetometerMeas);
  auto run = Start(sc, std::move(probe));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  EXPECT_EQ(run->Metrics("replay")["replayed_messages"], 10);
  ASSERT_EQ(got.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(got[i].header().sim_time_ns(), i * kSecond);
    EXPECT_DOUBLE_EQ(got[i].b_meas_B()[0], 1e-6 * i);
    EXPECT_DOUBLE_EQ(got[i].b_meas_B()[2], 3e-6);
  }
}

// A crafted recording whose topic claims a QoS kind that does not exist is refused, naming it.
TEST(KindReplay, ARecordedTopicWithAnUnknownQosKindIsRefused) {
  Scenario sc = Load(Header("kind_replay_qos", 5) + R"(
  - name: replay
    kind: replay
    file: crafted.db
)", "replay");
  {
    recorder::RecordingWriter w((std::filesystem::path(sc.file).parent_path() / "crafted.db").string());
    recorder::TopicRow t;
    t.name = topics::kMagnetometerMeas;
    t.type_name = "satsim::msg::MagnetometerMeasurement";
    t.qos = "best_guess";
    const int64_t id = w.AddTopic(t);
    const auto bytes = ToCdr(msg::MagnetometerMeasurement());
    w.Add(id, 0, 0, "magnetometer", 0, bytes.data(), bytes.size());
    w.Close();
  }
  try {
    nodes::MakeNode(sc.nodes[0], sc);
    FAIL() << "a recording with an unknown QoS kind was accepted";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("QoS kind 'best_guess'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("nodes.replay.file"), std::string::npos) << e.what();
  }
}

// ------------------------------------------------------------------------------ magnetometer_bridge
// The bridge to the (fake) serial-line unit, run by the node: without noise, each published field is the
// plant's field at that step quantized by the unit's count (|error| <= lsb/2 per axis), one per period.
TEST(KindMagnetometerBridge, PublishesThePlantsFieldAsTheUnitQuantizesIt) {
  const Scenario sc = Load(Header("kind_bridge", 20) + kLeoPlant + R"(
  - name: magnetometer
    kind: magnetometer_bridge
    rate_hz: 1
    lsb_nT: 5
    hardware: )" + std::string(SATSIM_BIN_DIR) + R"(/satsim-fake-magnetometer
    hardware_args: [--noise-nT, "0", --lsb-nT, "5"]
)", "magnetometer");
  auto probe = std::make_unique<Probe>(7, kSecond);
  const auto& meas = probe->Read<msg::MagnetometerMeasurement>(topics::kMagnetometerMeas);
  const auto& env = probe->Read<msg::Environment>(topics::kEnvironment);
  auto run = Start(sc, std::move(probe));
  ASSERT_EQ(run->rc, 0) << run->host->abort_reason();
  ASSERT_GE(meas.size(), 19u);
  int compared = 0;
  for (const auto& m : meas) {
    ASSERT_TRUE(m.valid());
    for (const auto& e : env) {
      if (e.header().sim_time_ns() != m.header().sim_time_ns()) continue;
      for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(m.b_meas_B()[k] - e.b_B()[k]), 2.5e-9 + 1e-15) << k;
      ++compared;
    }
  }
  EXPECT_EQ(compared, static_cast<int>(meas.size()));
}

}  // namespace
