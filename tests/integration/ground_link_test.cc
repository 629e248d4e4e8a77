// The CCSDS/PUS-C ground link (docs/ground-link.md) through a running scenarios/molniya_ops.yaml: a
// ground system's packets on UDP, the FSW's answers as TM. The test is the ground system: it builds its
// packets with link/pus.h and reads the TM with the same decoder `satsim-ground tm` uses; the hostile cases
// (a bad CRC, a lying length, an unknown service, another spacecraft's APID, an argument out of range, an
// activity in the past) each get the documented failure code, or silence, and the run goes on.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "harness.h"
#include "satsim/astro/epoch.h"
#include "satsim/link/loopback_udp.h"
#include "satsim/link/pus.h"
#include "satsim/link/telecommand_dictionary.h"
#include "xtce_decoder.h"

namespace satsim::test {
namespace {

using link::FailureCode;

constexpr int kDomain = 83;
constexpr int kTcPort = 20025, kTmPort = 20015;   // not the defaults: a user's run keeps its ports

// The test's end of the link: sends TCs, keeps every TM that comes.
class GroundSystem {
 public:
  GroundSystem() : udp_(std::make_unique<link::LoopbackUdp>()) { udp_->Open(kTmPort, kTcPort, "the test's TM port"); }
  void Send(const std::vector<uint8_t>& p) { ASSERT_TRUE(udp_->Send(p)); }
  // Frees the TM port for another ground program; what was heard stays.
  void Close() { udp_.reset(); }
  // Waits (wall time) until `done` holds for the TM heard so far.
  bool WaitFor(const std::function<bool(const std::vector<link::TmPacket>&)>& done, double timeout_s) {
    const double end = Now() + timeout_s;
    std::vector<uint8_t> d;
    while (!done(tm_)) {
      if (Now() > end) return false;
      if (!udp_->Receive(d, 100)) continue;
      const link::TmCheck c = link::CheckTm(d.data(), d.size());
      EXPECT_TRUE(c.ok) << c.reason;   // every TM the link emits decodes
      if (c.ok) {
        tm_.push_back(c.packet);
        raw_.push_back(d);
      }
    }
    return true;
  }
  const std::vector<link::TmPacket>& tm() const { return tm_; }
  const std::vector<std::vector<uint8_t>>& raw() const { return raw_; }   // the datagrams, as they came
  // Every TM heard, one line each (for a failure's message).
  std::string Log() const {
    std::string s;
    for (const auto& p : tm_) s += link::DescribeTm(p) + "\n";
    return s;
  }

 private:
  std::unique_ptr<link::LoopbackUdp> udp_;
  std::vector<link::TmPacket> tm_;
  std::vector<std::vector<uint8_t>> raw_;
};

link::TcPacket Tc(uint16_t seq, uint8_t service, uint8_t subtype, std::vector<uint8_t> data = {},
                  uint8_t flags = link::kAckAcceptance | link::kAckCompletion) {
  link::TcPacket p;
  p.apid = 100;
  p.sequence_count = seq;
  p.ack_flags = flags;
  p.service = service;
  p.subtype = subtype;
  p.source_id = 7;
  p.app_data = std::move(data);
  return p;
}

uint32_t RequestOf(const std::vector<uint8_t>& packet) { return link::RequestIdOf(packet.data()); }

// The reports about one request, in the order they came: "1.1", "17.2" (the test service's report names no
// request and is listed by position), "1.2:3" (a failure with its code).
std::vector<std::string> ReportsOf(const std::vector<link::TmPacket>& tm, uint32_t request) {
  std::vector<std::string> out;
  for (const auto& p : tm) {
    if (p.service == link::kServiceVerification && p.source_data.size() >= 4 && link::RequestIdOf(p.source_data.data()) == request) {
      std::string r = "1." + std::to_string(p.subtype);
      if (p.subtype % 2 == 0) r += ":" + std::to_string((p.source_data[4] << 8) | p.source_data[5]);
      out.push_back(r);
    }
  }
  return out;
}

std::string FailureTextOf(const std::vector<link::TmPacket>& tm, uint32_t request) {
  for (const auto& p : tm) {
    if (p.service != link::kServiceVerification || p.subtype % 2 != 0 || p.source_data.size() < 7) continue;
    if (link::RequestIdOf(p.source_data.data()) != request) continue;
    link::OctetReader in(p.source_data.data() + 6, p.source_data.size() - 6);
    return in.Text("failure_text");
  }
  return "";
}

TEST(GroundLink, AGroundSystemFliesMolniyaOpsThroughPusAndEveryBadPacketGetsItsCode) {
  const std::string dir = TestDir("ground_link");
  // The ops scenario, paced faster (the test waits less) and for 3 hours of sim time, on the test's ports.
  const std::string scenario = ScenarioVariant("scenarios/molniya_ops.yaml", dir + "/scenario.yaml", [](YAML::Node& root) {
    root["scenario"]["duration_s"] = 3 * 3600;
    root["runtime"]["pace"] = 300;
    NodeNamed(root, "link")["tc_port"] = kTcPort;
    NodeNamed(root, "link")["tm_port"] = kTmPort;
    NodeNamed(root, "link")["hk_period_s"] = 600;
  });
  GroundSystem gs;
  Launcher run({"run", scenario, "--no-plots", "--out", dir + "/run"}, kDomain, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(dir + "/run", 10, 60)) << ReadFile(dir + "/run.txt");
  // The link is up: a housekeeping report comes by itself.
  ASSERT_TRUE(gs.WaitFor([](const auto& tm) { return !tm.empty(); }, 30)) << ReadFile(dir + "/run.txt");

  // TC(17,1): acceptance, the test report, completion, in that order.
  const auto ping = link::EncodeTc(Tc(1, 17, 1, {}, link::kAckAll));
  gs.Send(ping);
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return ReportsOf(tm, RequestOf(ping)).size() >= 3; }, 30)) << gs.Log();
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(ping)), (std::vector<std::string>{"1.1", "1.3", "1.7"}));
  size_t test_reports = 0;
  for (const auto& p : gs.tm()) test_reports += p.service == 17 && p.subtype == 2;
  EXPECT_EQ(test_reports, 1u);

  // The hostile packets: each refused with its code (TM(1,2)), the rest of the run untouched.
  auto bad_crc = link::EncodeTc(Tc(2, 17, 1));
  bad_crc.back() ^= 0x01;
  auto bad_length = link::EncodeTc(Tc(3, 17, 1));
  bad_length.push_back(0);
  const auto unknown = link::EncodeTc(Tc(4, 200, 1));
  link::TcFrame sign3;
  sign3.command = static_cast<int32_t>(link::TcCommand::kThrusterOn);
  sign3.args = {30, 1};
  auto range_data = link::EncodeCommandData(sign3);
  range_data.back() = 3;
  const auto range = link::EncodeTc(Tc(5, 128, link::SubtypeOfCommand(sign3.command), range_data));
  auto other = Tc(6, 17, 1);
  other.apid = 101;
  const auto other_apid = link::EncodeTc(other);
  for (const auto& p : std::vector<std::vector<uint8_t>>{bad_crc, bad_length, unknown, range, other_apid}) gs.Send(p);
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return !ReportsOf(tm, RequestOf(range)).empty(); }, 30)) << gs.Log();
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(bad_crc)), (std::vector<std::string>{"1.2:3"}));
  EXPECT_NE(FailureTextOf(gs.tm(), RequestOf(bad_crc)).find("packet error control"), std::string::npos);
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(bad_length)), (std::vector<std::string>{"1.2:2"}));
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(unknown)), (std::vector<std::string>{"1.2:5"}));
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(range)), (std::vector<std::string>{"1.2:7"}));
  EXPECT_NE(FailureTextOf(gs.tm(), RequestOf(range)).find("args[1] (sign) = 3 is not +1 or -1"), std::string::npos)
      << FailureTextOf(gs.tm(), RequestOf(range));
  EXPECT_TRUE(ReportsOf(gs.tm(), RequestOf(other_apid)).empty());   // another spacecraft's: silence

  // A burn as ST[11] activities: BURN_ATTITUDE, then THRUSTER_ON for 30 s, released 1,200 s and 1,800 s
  // after the latest on-board time heard (the TM's time), and one activity in the past, alone, refused.
  const link::CucTime now = gs.tm().back().time;
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc("2026-01-01T00:00:00Z");
  const double tai0 = link::TaiSecondsOf(epoch.UnixTimeNs(0), 37);
  const double now_s = link::SecondsFromCuc(now) - tai0;
  auto activity = [&](uint16_t seq, link::TcCommand c, std::vector<double> args, double at_s) {
    link::TcFrame f;
    f.command = static_cast<int32_t>(c);
    f.args = std::move(args);
    return link::ScheduledActivity{link::CucFromSeconds(tai0 + at_s),
                                   link::EncodeTc(Tc(seq, 128, link::SubtypeOfCommand(f.command), link::EncodeCommandData(f),
                                                     link::kAckStart | link::kAckCompletion))};
  };
  const auto attitude = activity(10, link::TcCommand::kBurnAttitude, {1}, now_s + 1200);
  const auto fire = activity(11, link::TcCommand::kThrusterOn, {30, 1}, now_s + 1800);
  const auto insert = link::EncodeTc(Tc(12, 11, 4, link::EncodeActivities({attitude, fire})));
  const auto past = link::EncodeTc(Tc(13, 11, 4, link::EncodeActivities({activity(14, link::TcCommand::kThrusterOff, {}, 1.0)})));
  gs.Send(insert);
  gs.Send(past);
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return ReportsOf(tm, RequestOf(insert)).size() >= 2 && !ReportsOf(tm, RequestOf(past)).empty(); },
                         60))
      << gs.Log();
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(insert)), (std::vector<std::string>{"1.1", "1.7"}));
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(past)), (std::vector<std::string>{"1.2:10"}));
  // The schedule's detail report lists the two, in release order, as they were sent.
  const auto report = link::EncodeTc(Tc(15, 11, 9));
  gs.Send(report);
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return ReportsOf(tm, RequestOf(report)).size() >= 2; }, 30)) << gs.Log();
  const link::TmPacket* detail = nullptr;
  for (const auto& p : gs.tm()) {
    if (p.service == 11 && p.subtype == 10) detail = &p;
  }
  ASSERT_NE(detail, nullptr);
  const link::ActivitiesDecode listed = link::DecodeActivities(detail->source_data);
  ASSERT_EQ(listed.activities.size(), 2u) << listed.reason;
  EXPECT_EQ(listed.activities[0].packet, attitude.packet);
  EXPECT_EQ(listed.activities[1].packet, fire.packet);
  EXPECT_EQ(listed.activities[1].release_time, fire.release_time);
  // Each activity reports its start and completion when the FSW executes it, at its release time.
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return ReportsOf(tm, RequestOf(fire.packet)).size() >= 2; }, 60)) << gs.Log();
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(attitude.packet)), (std::vector<std::string>{"1.3", "1.7"}));
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(fire.packet)), (std::vector<std::string>{"1.3", "1.7"}));
  for (const auto& p : gs.tm()) {
    if (p.service == 1 && p.subtype == 3 && link::RequestIdOf(p.source_data.data()) == RequestOf(fire.packet)) {
      // Reported at the step the FSW executed it: at its release time, within the paced step (1 s) and one more.
      EXPECT_NEAR(link::SecondsFromCuc(p.time), link::SecondsFromCuc(fire.release_time), 2.0);
    }
  }

  // Events: the FSW's mode changes and the burn, as its telemetry shows them.
  auto events = [](const std::vector<link::TmPacket>& tm, uint16_t id) {
    size_t n = 0;
    for (const auto& p : tm) n += p.service == 5 && p.source_data.size() >= 2 && ((p.source_data[0] << 8) | p.source_data[1]) == id;
    return n;
  };
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return events(tm, link::kEventBurnEnded) >= 1; }, 60)) << gs.Log();
  EXPECT_EQ(events(gs.tm(), link::kEventBurnStarted), 1u);
  EXPECT_EQ(events(gs.tm(), link::kEventBurnEnded), 1u);
  EXPECT_GE(events(gs.tm(), link::kEventModeChanged), 2u);   // to the burn attitude, to burning, ...
  EXPECT_EQ(events(gs.tm(), link::kEventTcExecuted), 2u);

  // ST[11]'s release switch: with release disabled (TC(11,2)) an activity whose time comes is deleted, not
  // released (TM(1,4) SCHEDULE_DISABLED, event ACTIVITY_NOT_RELEASED); TC(11,1) enables release again;
  // TC(11,3) deletes what the schedule holds and disables release (ECSS-E-ST-70-41C 6.11.4.4).
  const double later_s = link::SecondsFromCuc(gs.tm().back().time) - tai0;
  const auto disable = link::EncodeTc(Tc(20, 11, 2));
  const auto held = activity(21, link::TcCommand::kNoop, {}, later_s + 300);
  const auto insert_held = link::EncodeTc(Tc(22, 11, 4, link::EncodeActivities({held})));
  gs.Send(disable);
  gs.Send(insert_held);
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return events(tm, link::kEventActivityNotReleased) >= 1; }, 60)) << gs.Log();
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(disable)), (std::vector<std::string>{"1.1", "1.7"}));
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(insert_held)), (std::vector<std::string>{"1.1", "1.7"}));
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(held.packet)), (std::vector<std::string>{"1.4:11"}));
  EXPECT_NE(FailureTextOf(gs.tm(), RequestOf(held.packet)).find("release is disabled"), std::string::npos);
  EXPECT_EQ(events(gs.tm(), link::kEventActivityNotReleased), 1u);
  EXPECT_EQ(events(gs.tm(), link::kEventScheduleReleaseDisabled), 1u);
  const double reset_s = link::SecondsFromCuc(gs.tm().back().time) - tai0;
  const auto enable = link::EncodeTc(Tc(23, 11, 1));
  const auto dropped = activity(24, link::TcCommand::kNoop, {}, reset_s + 3600);
  const auto insert_dropped = link::EncodeTc(Tc(25, 11, 4, link::EncodeActivities({dropped})));
  const auto reset = link::EncodeTc(Tc(26, 11, 3));
  const auto empty_report = link::EncodeTc(Tc(27, 11, 9));
  for (const auto& p : {enable, insert_dropped, reset, empty_report}) gs.Send(p);
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return ReportsOf(tm, RequestOf(empty_report)).size() >= 2; }, 30)) << gs.Log();
  for (const auto& p : {enable, insert_dropped, reset}) EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(p)), (std::vector<std::string>{"1.1", "1.7"}));
  EXPECT_EQ(events(gs.tm(), link::kEventScheduleReleaseEnabled), 1u);
  EXPECT_EQ(events(gs.tm(), link::kEventScheduleReset), 1u);
  const link::TmPacket* after_reset = nullptr;
  for (const auto& p : gs.tm()) {
    if (p.service == 11 && p.subtype == 10) after_reset = &p;
  }
  ASSERT_NE(after_reset, nullptr);
  EXPECT_EQ(link::DecodeActivities(after_reset->source_data).activities.size(), 0u);
  // More activities than the schedule holds (schedule_capacity 1,024): all refused, QUEUE_FULL naming the limit;
  // a TC(11,1) with application data: APPLICATION_DATA. Neither changes the schedule.
  std::vector<link::ScheduledActivity> too_many;
  for (uint16_t i = 0; i < 1025; ++i) too_many.push_back(activity(static_cast<uint16_t>(100 + i), link::TcCommand::kNoop, {}, reset_s + 7200));
  const auto overfull = link::EncodeTc(Tc(28, 11, 4, link::EncodeActivities(too_many)));
  const auto enable_with_data = link::EncodeTc(Tc(29, 11, 1, {0x01}));
  gs.Send(overfull);
  gs.Send(enable_with_data);
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) { return !ReportsOf(tm, RequestOf(enable_with_data)).empty(); }, 30)) << gs.Log();
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(overfull)), (std::vector<std::string>{"1.2:9"}));
  EXPECT_NE(FailureTextOf(gs.tm(), RequestOf(overfull)).find("1025 activities do not fit"), std::string::npos)
      << FailureTextOf(gs.tm(), RequestOf(overfull));
  EXPECT_NE(FailureTextOf(gs.tm(), RequestOf(overfull)).find("schedule_capacity 1024"), std::string::npos);
  EXPECT_EQ(ReportsOf(gs.tm(), RequestOf(enable_with_data)), (std::vector<std::string>{"1.2:6"}));
  // The schedule's housekeeping says so at its next report: release disabled, nothing held, one deleted.
  auto last_hk = [&](uint16_t structure) {
    std::map<std::string, double> v;
    for (const auto& p : gs.tm()) {
      if (p.service != 3 || p.subtype != 25 || p.source_data.size() < 2) continue;
      link::OctetReader in(p.source_data.data(), p.source_data.size());
      if (in.U16("structure_id") != structure) continue;
      for (const auto& q : link::HousekeepingStructures()[structure - 1].parameters) v[q.name] = in.F64(q.name.c_str());
    }
    return v;
  };
  const size_t heard = gs.tm().size();
  ASSERT_TRUE(gs.WaitFor([&](const auto& tm) {
    for (size_t i = heard; i < tm.size(); ++i) {
      if (tm[i].service == 3 && tm[i].source_data.size() >= 2 && tm[i].source_data[1] == link::kStructureSchedule) return true;
    }
    return false;
  }, 30)) << gs.Log();
  auto schedule = last_hk(link::kStructureSchedule);
  EXPECT_EQ(schedule["release_enabled"], 0);
  EXPECT_EQ(schedule["activities"], 0);
  EXPECT_EQ(schedule["inserted"], 4);
  EXPECT_EQ(schedule["released"], 2);
  EXPECT_EQ(schedule["not_released"], 1);
  EXPECT_EQ(schedule["deleted"], 1);
  EXPECT_EQ(schedule["capacity"], 1024);
  EXPECT_TRUE(std::isnan(schedule["next_release"]));
  // Device health: the spacecraft's receiver and thruster nominal; the kinds it does not have NaN.
  auto health = last_hk(link::kStructureDeviceHealth);
  ASSERT_EQ(health.size(), link::HealthStructureDeviceKinds().size());
  for (const auto& [name, v] : health) {
    if (name == "gnss_health" || name == "thruster_health") {
      EXPECT_EQ(v, 0) << name;
    } else {
      EXPECT_TRUE(std::isnan(v)) << name << " = " << v;
    }
  }

  // What a user runs (docs/ground-link.md): `satsim-ground uplink PLAN --ccsds` sends a plan (molniya_maintenance's
  // days 180..208) as one TC(11,4) and prints the TM(1,x) answers; it listens on the TM port, so the test's
  // ground system gives it up first.
  Launcher plan({"plan", SourceDir() + "/scenarios/molniya_maintenance.yaml", "--from", "15552000", "--to", "18000000", "--out",
                 dir + "/plan.json"},
                kDomain, dir + "/plan.txt", "satsim-ground");
  ASSERT_EQ(plan.Wait(120).exit_code, 0);
  const int planned = static_cast<int>(ReadJson(dir + "/plan.json")["telecommands"].size());
  ASSERT_GE(planned, 3);
  gs.Close();
  Launcher up({"uplink", dir + "/plan.json", "--scenario", scenario, "--ccsds", "127.0.0.1:" + std::to_string(kTcPort), "--tm-port",
               std::to_string(kTmPort), "--timeout-s", "60"},
              kDomain, dir + "/uplink.txt", "satsim-ground");
  const Result u = up.Wait(120);
  EXPECT_EQ(u.exit_code, 0) << u.output;
  EXPECT_NE(u.output.find(std::to_string(planned) + " telecommands of " + dir + "/plan.json as 1 TC(11,4)"), std::string::npos) << u.output;
  EXPECT_NE(u.output.find("TM(1,1) successful acceptance"), std::string::npos) << u.output;
  EXPECT_NE(u.output.find("1 TC(11,4) accepted, 0 refused"), std::string::npos) << u.output;

  const Result r = run.Wait(300);
  ExpectCompleted(r, dir + "/run");
  const auto m = ReadJson(dir + "/run/summary.json")["metrics"];
  EXPECT_EQ(m["link_tc_other_apid"].get<int>(), 1);
  EXPECT_EQ(m["link_tc_refused"].get<int>(), 7);   // CRC, length, service, range, release time, capacity, data
  EXPECT_EQ(m["link_telecommands_sent"].get<int>(), 2);
  EXPECT_EQ(m["link_activities_inserted"].get<int>(), 4 + planned);
  EXPECT_EQ(m["link_activities_released"].get<int>(), 2);
  EXPECT_EQ(m["link_activities_not_released"].get<int>(), 1);
  EXPECT_EQ(m["link_activities_deleted"].get<int>(), 1);
  EXPECT_EQ(m["link_activities_left"].get<int>(), planned);   // the plan's, held for day 180 on
  EXPECT_EQ(m["link_tm_send_failures"].get<int>(), 0);
  EXPECT_EQ(m["fsw_tc_accepted"].get<int>(), 2);
  EXPECT_EQ(m["fsw_tc_executed"].get<int>(), 2);
  EXPECT_EQ(m["fsw_burns_started"].get<int>(), 1);
  // 30 s commanded; paced (the thruster runs once a second on the newest command it has: one of its
  // seconds may fall before the command came): 29..30 s on, at 1 N and 220 s: on-time / (220 * 9.80665) kg.
  const double on_s = m["thruster_on_time_s"].get<double>();
  EXPECT_GE(on_s, 29.0);
  EXPECT_LE(on_s, 30.0);
  EXPECT_NEAR(m["thruster_propellant_used_kg"].get<double>(), on_s / (220 * 9.80665), 1e-9);
  // The housekeeping after the burn says the same propellant; its orbit moves (the FSW takes the paced
  // receiver's newest fix).
  double hk_propellant = 0;
  std::set<double> hk_x;
  for (const auto& p : gs.tm()) {
    if (p.service != 3 || p.subtype != 25) continue;
    link::OctetReader in(p.source_data.data(), p.source_data.size());
    const uint16_t structure = in.U16("structure_id");
    ASSERT_TRUE(structure >= 1 && structure <= link::HousekeepingStructures().size()) << structure;
    for (const auto& q : link::HousekeepingStructures()[structure - 1].parameters) {
      const double v = in.F64(q.name.c_str());
      if (q.name == "propellant_mass" && std::isfinite(v)) hk_propellant = v;
      if (q.name == "p_NB_N_0" && std::isfinite(v) && v != 0) hk_x.insert(v);
    }
    EXPECT_EQ(in.remaining(), 0u);
  }
  EXPECT_GT(hk_propellant, 0);
  EXPECT_GE(hk_x.size(), 3u);

  // A ground system with nothing but the mission database (groundstation/mdb/satsim.xml) decodes every TM
  // the link sent to the values the link's own decoder reads.
  const link::test::XtceDecoder mdb(ReadFile(SourceDir() + "/groundstation/mdb/satsim.xml"));
  ASSERT_EQ(gs.raw().size(), gs.tm().size());
  std::set<std::string> containers;
  for (size_t i = 0; i < gs.raw().size(); ++i) {
    const link::TmPacket& p = gs.tm()[i];
    auto d = mdb.Decode(gs.raw()[i]);
    containers.insert(d.container);
    const std::string c = "TM_" + std::to_string(p.service) + "_" + std::to_string(p.subtype);
    EXPECT_EQ(d.container.rfind(c, 0), 0u) << d.container << " for " << link::DescribeTm(p);
    EXPECT_EQ(d.numbers["ccsds_sequence_count"], p.sequence_count);
    EXPECT_EQ(d.numbers["pus_message_type_counter"], p.message_type_counter);
    EXPECT_EQ(d.numbers["pus_time"], link::SecondsFromCuc(p.time));
    if (p.service == 1) {
      EXPECT_EQ(d.numbers[c + "_request_id"], link::RequestIdOf(p.source_data.data()));
    }
  }
  // Verification success and failure, the test report, the schedule, housekeeping, events: all were seen.
  for (const char* c : {"TM_1_1", "TM_1_2", "TM_1_3", "TM_1_7", "TM_17_2", "TM_11_10", "TM_3_25_orbit_fsw", "TM_3_25_device_health",
                        "TM_3_25_schedule", "TM_1_4", "TM_5_1", "TM_5_2"}) {
    EXPECT_TRUE(containers.count(c)) << c;
  }
}

size_t EventsOf(const std::vector<link::TmPacket>& tm, uint16_t id) {
  size_t n = 0;
  for (const auto& p : tm) n += p.service == 5 && p.source_data.size() >= 2 && ((p.source_data[0] << 8) | p.source_data[1]) == id;
  return n;
}

TEST(GroundLink, OutOfContactTelecommandsWaitForTheNextPassAndTheStoredTelemetryFollows) {
  const std::string dir = TestDir("ground_link_contact");
  // molniya_maintenance's phase (at perigee, far south at t = 0): below Shchelkovo's mask for the first
  // 2.35 h (a two-body estimate of the site's elevation, 10 s steps: AOS at 8,470 s).
  const std::string scenario = ScenarioVariant("scenarios/molniya_ops.yaml", dir + "/scenario.yaml", [](YAML::Node& root) {
    root["scenario"]["duration_s"] = 3 * 3600;
    root["runtime"]["pace"] = 300;
    NodeNamed(root, "plant")["orbit"]["raan_deg"] = 0;
    NodeNamed(root, "plant")["orbit"]["true_anomaly_deg"] = 0;
    NodeNamed(root, "link")["tc_port"] = kTcPort + 200;
    NodeNamed(root, "link")["tm_port"] = kTmPort + 200;
    NodeNamed(root, "link")["hk_period_s"] = 600;
  });
  link::LoopbackUdp udp;
  udp.Open(kTmPort + 200, kTcPort + 200, "the test's TM port");
  std::vector<link::TmPacket> tm;
  auto wait_for = [&](const std::function<bool()>& done, double timeout_s) {
    const double end = Now() + timeout_s;
    std::vector<uint8_t> d;
    while (!done()) {
      if (Now() > end) return false;
      if (!udp.Receive(d, 100)) continue;
      const link::TmCheck c = link::CheckTm(d.data(), d.size());
      EXPECT_TRUE(c.ok) << c.reason;
      if (c.ok) tm.push_back(c.packet);
    }
    return true;
  };
  auto log = [&] {
    std::string s;
    for (const auto& p : tm) s += link::DescribeTm(p) + "\n";
    return s;
  };
  Launcher run({"run", scenario, "--no-plots", "--no-record", "--out", dir + "/run"}, kDomain, dir + "/run.txt");
  ASSERT_TRUE(WaitForStep(dir + "/run", 60, 60)) << ReadFile(dir + "/run.txt");
  // Out of contact nothing comes down: no housekeeping in the first minutes.
  EXPECT_FALSE(wait_for([&] { return !tm.empty(); }, 2)) << log();
  // A TC(17,1) now: the ground station says at once that it waits (TM(5,2), NOT_IN_CONTACT), nothing else.
  link::TcPacket ping;
  ping.apid = 100;
  ping.sequence_count = 40;
  ping.ack_flags = link::kAckAll;
  ping.service = 17;
  ping.subtype = 1;
  const auto packet = link::EncodeTc(ping);
  ASSERT_TRUE(udp.Send(packet));
  ASSERT_TRUE(wait_for([&] { return EventsOf(tm, link::kEventTcWaitingForContact) == 1; }, 30)) << log();
  ASSERT_EQ(tm.size(), 1u) << log();
  link::OctetReader ev(tm[0].source_data.data(), tm[0].source_data.size());
  EXPECT_EQ(ev.U16("event_id"), link::kEventTcWaitingForContact);
  EXPECT_EQ(ev.U32("request_id"), link::RequestIdOf(packet.data()));
  EXPECT_EQ(ev.U16("failure_code"), static_cast<uint16_t>(FailureCode::kNotInContact));
  EXPECT_NE(ev.Text("text").find("held for the next contact"), std::string::npos);
  // At the acquisition: the event, the stored housekeeping of the pass before (oldest first), then the
  // waiting TC's answers.
  ASSERT_TRUE(wait_for([&] { return ReportsOf(tm, link::RequestIdOf(packet.data())).size() >= 3; }, 120)) << log();
  EXPECT_EQ(ReportsOf(tm, link::RequestIdOf(packet.data())), (std::vector<std::string>{"1.1", "1.3", "1.7"}));
  size_t aos = tm.size();
  for (size_t i = 0; i < tm.size(); ++i) {
    if (tm[i].service == 5 && ((tm[i].source_data[0] << 8) | tm[i].source_data[1]) == link::kEventContactAcquired) aos = std::min(aos, i);
  }
  ASSERT_LT(aos, tm.size()) << log();
  const astro::Epoch epoch = astro::Epoch::FromIsoUtc("2026-01-01T00:00:00Z");
  const double tai0 = link::TaiSecondsOf(epoch.UnixTimeNs(0), 37);
  const double aos_s = link::SecondsFromCuc(tm[aos].time) - tai0;
  EXPECT_GT(aos_s, 8470 - 600) << log();   // the two-body estimate, within 10 minutes
  EXPECT_LT(aos_s, 8470 + 600) << log();
  size_t stored = 0;
  double last = -1;
  for (size_t i = aos + 1; i < tm.size(); ++i) {
    const double t = link::SecondsFromCuc(tm[i].time) - tai0;
    if (t >= aos_s) break;   // (what follows the store is of the contact)
    EXPECT_GE(t, last) << "the store comes down oldest first";
    last = t;
    stored += tm[i].service == 3;
  }
  EXPECT_GE(stored, 3u * 8) << log();   // the three structures every 600 s of the 8,470 s before, at least 8 of each
  const Result r = run.Wait(300);
  ExpectCompleted(r, dir + "/run");
  const auto m = ReadJson(dir + "/run/summary.json")["metrics"];
  EXPECT_EQ(m["link_contacts"], 1);
  EXPECT_EQ(m["link_tc_waited"], 1);
  EXPECT_EQ(m["link_tc_waiting"], 0);
  EXPECT_GE(m["link_tm_stored"].get<int>(), 24);
  EXPECT_EQ(m["link_tm_in_store"], 0);
  EXPECT_EQ(m["link_tm_store_dropped"], 0);
  EXPECT_NEAR(m["link_contact_time_s"].get<double>(), 3 * 3600 - aos_s, 5);
}

// The burns of a run (maintenance_burns.csv): start (days), duration (s), dv (m/s).
std::vector<std::array<double, 3>> BurnsOf(const std::string& dir) {
  std::vector<std::array<double, 3>> out;
  std::istringstream in(ReadFile(dir + "/maintenance_burns.csv"));
  std::string line;
  std::getline(in, line);   // the header
  while (std::getline(in, line)) {
    std::array<double, 3> b{};
    EXPECT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf", &b[0], &b[1], &b[2]), 3) << line;
    out.push_back(b);
  }
  return out;
}

TEST(GroundLink, AYearOfMaintenanceWithThePlannerOnTheLinkGivesTheDdsPathsBurnsAndMetrics) {
  const std::string dir = TestDir("ground_link_maintenance");
  const std::string reference = SourceDir() + "/scenarios/molniya_maintenance.yaml";
  // The DDS path's figures: the scenario wired in one process (Maintenance.* shows it is the DDS run's truth, bit for bit).
  const Result dds = RunSatsim({"run", reference, "--inprocess", "--no-record", "--no-plots", "--out", dir + "/dds"}, kDomain, dir + "/dds.txt");
  ASSERT_EQ(dds.exit_code, 0) << dds.output;
  // The same year with the ground station speaking PUS through a ccsds_link node in its process, over UDP.
  const std::string scenario = ScenarioVariant("scenarios/molniya_maintenance.yaml", dir + "/scenario.yaml", [](YAML::Node& root) {
    root["scenario"]["plots"] = YAML::Node(YAML::NodeType::Sequence);
    NodeNamed(root, "ground")["link"] = "ccsds";
    YAML::Node link;
    link["name"] = "link";
    link["kind"] = "ccsds_link";
    link["process"] = "link";   // its own executable: satsim-ground-link
    link["tc_port"] = kTcPort + 100;
    link["tm_port"] = kTmPort + 100;
    link["poll_period_s"] = 3600;
    link["hk_period_s"] = 86400;
    root["nodes"].push_back(link);
  });
  const Result r = RunSatsim({"run", scenario, "--no-plots", "--out", dir + "/link"}, kDomain, dir + "/link.txt");
  ExpectCompleted(r, dir + "/link");
  const auto m = ReadJson(dir + "/link/summary.json")["metrics"];
  const auto d = ReadJson(dir + "/dds/summary.json")["metrics"];
  // Every telecommand went as an activity of a TC(11,4), was released, accepted, executed and reported.
  EXPECT_GT(m["ground_link_tc_packets"].get<int>(), 0);
  EXPECT_EQ(m["ground_link_send_failures"], 0);
  EXPECT_EQ(m["ground_link_activities_unfinished"], 0);
  EXPECT_EQ(m["ground_telecommands_sent"], d["ground_telecommands_sent"]);
  EXPECT_EQ(m["link_activities_inserted"], m["ground_telecommands_sent"]);
  EXPECT_EQ(m["link_activities_released"], m["ground_telecommands_sent"]);
  EXPECT_EQ(m["ground_acks"], m["ground_telecommands_sent"]);
  EXPECT_EQ(m["ground_executed"], m["ground_telecommands_sent"]);
  EXPECT_EQ(m["ground_nacks"], 0);
  EXPECT_EQ(m["fsw_tc_executed"], d["fsw_tc_executed"]);
  EXPECT_EQ(m["link_tc_refused"], 0);
  // The same burns. The release times are CUC on the link (2^-16 s: each command within 7.6 us of the DDS
  // path's) and the link adds steps of its own (polls, releases), so the plant's truth is not the DDS path's to
  // the bit and a later plan can move a burn by a fraction of a second: measured, the first cycle's two burns
  // start at the same microday, day 359's two 0.26 s later (3e-6 days). Allowed: 5e-6 days (0.43 s).
  const auto a = BurnsOf(dir + "/link"), b = BurnsOf(dir + "/dds");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 2u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i][0], b[i][0], 5e-6) << "burn " << i;   // days
    EXPECT_NEAR(a[i][1], b[i][1], 0.11) << "burn " << i;
    EXPECT_NEAR(a[i][2], b[i][2], 2e-5 + 1e-4 * std::abs(b[i][2])) << "burn " << i;
  }
  // The same metrics.
  EXPECT_EQ(m["burns"], d["burns"]);
  EXPECT_EQ(m["bound_violations"], 0);
  EXPECT_EQ(m["sun_constraint_violations"], 0);
  for (const char* k : {"total_dv_mps", "propellant_kg"}) EXPECT_NEAR(m[k].get<double>(), d[k].get<double>(), 1e-6 * d[k].get<double>()) << k;
  for (const char* k : {"hp_min_km", "hp_max_km"}) EXPECT_NEAR(m[k].get<double>(), d[k].get<double>(), 1e-3) << k;
  EXPECT_NEAR(m["raan_dev_max_deg"].get<double>(), d["raan_dev_max_deg"].get<double>(), 1e-5);
  EXPECT_NEAR(m["allowed_orbit_fraction"].get<double>(), d["allowed_orbit_fraction"].get<double>(), 1e-9);
}

TEST(GroundLink, APortInUseOrANonLoopbackHostIsRefusedNamingTheField) {
  const std::string dir = TestDir("ground_link_refused");
  const std::string remote = ScenarioVariant("scenarios/molniya_ops.yaml", dir + "/remote.yaml", [](YAML::Node& root) {
    NodeNamed(root, "link")["host"] = "0.0.0.0";
  });
  const Result v = RunSatsim({"validate", remote}, kDomain, dir + "/validate.txt");
  EXPECT_NE(v.exit_code, 0);
  EXPECT_NE(v.output.find("host"), std::string::npos) << v.output;
  EXPECT_NE(v.output.find("loopback only"), std::string::npos) << v.output;
  // The TC port already bound by another program: the link fails at start-up naming tc_port and the port.
  link::LoopbackUdp squatter;
  squatter.Open(kTcPort, kTmPort, "the test's squatter");
  const std::string scenario = ScenarioVariant("scenarios/molniya_ops.yaml", dir + "/scenario.yaml", [](YAML::Node& root) {
    root["scenario"]["duration_s"] = 600;
    NodeNamed(root, "link")["tc_port"] = kTcPort;
    NodeNamed(root, "link")["tm_port"] = kTmPort + 1;
  });
  const Result r = RunSatsim({"run", scenario, "--no-plots", "--no-record", "--out", dir + "/run"}, kDomain, dir + "/run.txt");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("tc_port = " + std::to_string(kTcPort) + ": cannot bind 127.0.0.1:" + std::to_string(kTcPort)),
            std::string::npos)
      << r.output;
}

}  // namespace
}  // namespace satsim::test
