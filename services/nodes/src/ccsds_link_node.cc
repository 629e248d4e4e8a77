// The CCSDS ground link (docs/ground-link.md): between a ground system on UDP (YAMCS, OpenC3 COSMOS, or
// `satsim-ground tm` / `uplink --ccsds`) and the spacecraft's DDS topics. It receives PUS-C telecommands
// (CCSDS Space Packets, one per datagram) on 127.0.0.1:`tc_port`, checks them (link/pus.h), turns the
// spacecraft's own commands into the on-board Telecommand samples the FSW checks and queues (immediate:
// now + `immediate_lead_s`; ST[11] activities: at their release times), follows the FSW's ACKs and answers
// with PUS-C telemetry to 127.0.0.1:`tm_port`: request verification (ST[01]), the test service (ST[17]),
// the time-based schedule (ST[11]: the link holds the activities and releases each to the FSW
// `release_lead_s` before its release time, to be executed at it; release can be disabled, the schedule
// reset), housekeeping (ST[03]: the FSW's telemetry, device health, the schedule) and events (ST[05]:
// telecommands refused, executed or failed, the FSW's mode changes and burns, device health changes, the
// schedule's). Loopback only. The link polls its socket every `poll_period_s` of sim time.
//
// With a `site` (a ground station's place, docs/ground.md) the link is up only while the spacecraft is above
// the site's mask in the plant's truth: out of contact the spacecraft's TM is stored on board and downlinked
// at the next acquisition, and telecommands wait at the ground station for it (TM(5,2) TC_WAITING_FOR_CONTACT
// at once, from the ground segment); CONTACT_ACQUIRED / CONTACT_LOST events mark the passes.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <map>

#include "device_node.h"
#include "maintenance_nodes.h"
#include "satsim/astro/epoch.h"
#include "satsim/ground/site.h"
#include "satsim/fsw/orbit_executive.h"
#include "satsim/link/loopback_udp.h"
#include "satsim/link/pus.h"
#include "satsim/link/telecommand_dictionary.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;
using link::FailureCode;

namespace {

// The failure code of an FSW NACK, from the field its reason names first (fsw/telecommands.h's order).
FailureCode CodeOfNack(const std::string& reason) {
  auto starts = [&](const char* p) { return reason.rfind(p, 0) == 0; };
  if (starts("sequence_number")) return FailureCode::kSequence;
  if (starts("args") || starts("command")) return FailureCode::kArgumentRange;
  if (starts("exec_time")) return FailureCode::kReleaseTime;
  if (starts("queue")) return FailureCode::kQueueFull;
  if (starts("crc32")) return FailureCode::kCrc;
  return FailureCode::kRefused;
}

class CcsdsLinkNode final : public Node {
 public:
  CcsdsLinkNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id), epoch_(astro::Epoch::FromIsoUtc(sc.epoch_utc)) {
    ConfigReader r = NodeConfig(spec, sc);
    const CcsdsLinkEnds ends = CcsdsLinkEndsOf(r, spec);
    apid_ = ends.apid;
    const std::string host = r.String("host", "127.0.0.1");
    if (host != "127.0.0.1") r.Fail("host", "= '" + host + "': the ground link is loopback only (127.0.0.1)");
    tc_port_ = ends.tc_port;
    tm_port_ = ends.tm_port;
    if (tc_port_ == tm_port_) r.Fail("tm_port", "= " + std::to_string(tm_port_) + " is tc_port too: TC and TM need two ports");
    poll_ns_ = Ns(r.Number("poll_period_s", 0.01, 3600.0, 1.0));
    const double hk_s = r.Number("hk_period_s", 0.1, 86400.0, 10.0);
    const ConfigReader per = r.OptionalChild("housekeeping");   // a period per structure, by name
    for (const link::HousekeepingStructure& h : link::HousekeepingStructures()) hk_.push_back({&h, Ns(per.Number(h.name, 0.1, 86400.0, hk_s)), 0});
    per.Finish();
    lead_ns_ = Ns(r.Number("immediate_lead_s", 0.0, 3600.0, 1.0));
    // An activity goes to the FSW's queue this long before its release time: longer than the FSW's longest
    // interval between its own steps (it reads its input only then: its telemetry period), so that it holds
    // the activity before its time. Default: two hours, twice the orbit FSW's default telemetry period.
    release_lead_ns_ = Ns(r.Number("release_lead_s", 0.001, 86400.0, 7200.0));
    capacity_ = static_cast<size_t>(r.Integer("schedule_capacity", 1, 65535, 1024));
    if (r.Has("site")) {
      const ConfigReader site = r.Child("site");
      site_ = ReadGroundSite(site);
      site.Finish();
      has_site_ = true;
    }
    store_capacity_ = static_cast<size_t>(r.Integer("tm_store_capacity", 1, 1000000, 10000));
    waiting_capacity_ = static_cast<size_t>(r.Integer("tc_waiting_capacity", 1, 100000, 1000));
    next_sequence_ = static_cast<uint32_t>(r.Integer("first_sequence", 1, 1000000000, 1));
    leap_seconds_ = ends.leap_seconds;
    r.Finish();
    tc_out_ = &DeclareOutput<msg::Telecommand>(CcsdsLinkPorts(), "tc");
    acks_ = &DeclareInput<msg::TelecommandAck>(CcsdsLinkPorts(), "acks");
    telemetry_ = &DeclareInput<msg::FswTelemetry>(CcsdsLinkPorts(), "telemetry");
    health_ = &DeclareInput<msg::DeviceFailureStatus>(CcsdsLinkPorts(), "device_health");
    truth_ = &DeclareInput<msg::PlantTruth>(CcsdsLinkPorts(), "truth");
    // The device-health structure: the spacecraft's devices of its kinds (instance 1), nominal at the start.
    for (const NodeSpec& n : sc.nodes) {
      const auto& kinds = link::HealthStructureDeviceKinds();
      if (n.spacecraft_id != spec.spacecraft_id || n.instance != 1 || std::find(kinds.begin(), kinds.end(), n.kind) == kinds.end()) continue;
      health_point_of_device_[n.name] = "link.health." + n.kind;
      points_["link.health." + n.kind] = static_cast<double>(devices::Health::kNominal);
    }
  }

  void Initialize(const InitContext&) override {
    udp_.Open(tc_port_, tm_port_, "ground link '" + name() + "': tc_port");
    spdlog::info("{}: CCSDS/PUS-C ground link for APID {}: TC on 127.0.0.1:{}, TM to 127.0.0.1:{}; CUC time in TAI seconds "
                 "since 1958 (TAI - UTC = {} s)",
                 name(), apid_, tc_port_, tm_port_, leap_seconds_);
    if (has_site_) {
      spdlog::info("{}: ground site {:.4f} deg N, {:.4f} deg E, {:.0f} m, mask {:.1f} deg: the link is up only in contact", name(),
                   site_.latitude_deg, site_.longitude_deg, site_.height_m, site_.elevation_mask_deg);
    }
  }

  int64_t Step(const StepContext& ctx) override {
    now_ns_ = ctx.t_ns;
    for (const auto& a : acks_->samples()) OnAck(a);
    for (const auto& t : telemetry_->samples()) OnTelemetry(t);
    for (const auto& h : health_->samples()) OnDeviceHealth(h);
    if (has_site_) UpdateContact();
    std::vector<uint8_t> d;
    while (udp_.Receive(d)) {
      if (has_site_ && !in_contact_) {
        Wait(std::move(d));
        d = {};
        continue;
      }
      OnDatagram(d);
    }
    Release();
    int64_t next = (ctx.t_ns / poll_ns_ + 1) * poll_ns_;
    for (Periodic& h : hk_) {
      if (ctx.t_ns >= h.next_ns) {
        Housekeeping(*h.structure);
        h.next_ns = (ctx.t_ns / h.period_ns + 1) * h.period_ns;
      }
      next = std::min(next, h.next_ns);
    }
    if (!schedule_.empty()) next = std::min(next, std::max(ctx.t_ns + 1, schedule_.begin()->first - release_lead_ns_));
    return next;
  }

  void Finalize(nlohmann::json& m) override {
    m["link_tc_received"] = received_;
    m["link_tc_refused"] = refused_;
    m["link_tc_other_apid"] = silent_;
    m["link_telecommands_sent"] = sent_;
    m["link_activities_inserted"] = inserted_;
    m["link_activities_released"] = released_;
    m["link_activities_not_released"] = not_released_;
    m["link_activities_deleted"] = deleted_;
    m["link_activities_left"] = schedule_.size();
    m["link_tm_sent"] = tm_sent_;
    m["link_tm_send_failures"] = tm_failures_;
    if (has_site_) {
      m["link_contacts"] = contacts_;
      m["link_contact_time_s"] = (contact_ns_ + (in_contact_ ? now_ns_ - aos_ns_ : 0)) * 1e-9;
      m["link_tc_waited"] = waited_;
      m["link_tc_waiting"] = waiting_.size();
      m["link_tc_waiting_dropped"] = waiting_dropped_;
      m["link_tm_stored"] = stored_;
      m["link_tm_in_store"] = store_.size();
      m["link_tm_store_dropped"] = store_dropped_;
    }
  }

 private:
  // A telecommand the link sent to the FSW, and the request it came from (an immediate TC(128,x), or a
  // released activity: its own TC packet's request).
  struct Sent {
    uint32_t request_id = 0;
    uint8_t ack_flags = 0;
    uint16_t source_id = 0;
    bool accepted = false;
    int64_t exec_time_ns = 0;
  };
  // An activity of the time-based schedule: held by the link until `release_lead_s` before its release.
  struct Activity {
    Sent request;
    uint32_t parent = 0;           // the TC(11,4) that inserted it (its request ID)
    link::CucTime release;
    std::vector<uint8_t> packet;   // the activity's TC packet (ST[11]'s detail report)
    link::TcFrame frame;
  };
  struct Periodic {
    const link::HousekeepingStructure* structure;
    int64_t period_ns, next_ns;
  };

  static int64_t Ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }
  double TaiNow() const { return link::TaiSecondsOf(epoch_.UnixTimeNs(now_ns_), leap_seconds_); }
  // Sim time of a CUC time (TAI since 1958).
  int64_t SimNsOf(const link::CucTime& t) const {
    const double tai0 = link::TaiSecondsOf(epoch_.UnixTimeNs(0), leap_seconds_);
    return Ns(link::SecondsFromCuc(t) - tai0);
  }

  // A TM packet: sent to the ground system now; from the spacecraft out of contact, stored on board until the
  // next contact (the oldest dropped when the store is full). `ground_side`: the ground segment's own report.
  void Tm(uint8_t service, uint8_t subtype, std::vector<uint8_t> data, uint16_t destination = 0, bool ground_side = false) {
    link::TmPacket p;
    p.apid = apid_;
    p.sequence_count = tm_sequence_;
    tm_sequence_ = static_cast<uint16_t>((tm_sequence_ + 1) % link::kSequenceCountModulo);
    p.service = service;
    p.subtype = subtype;
    p.message_type_counter = counters_[{service, subtype}]++;
    p.destination_id = destination;
    p.time = link::CucFromSeconds(TaiNow());
    p.source_data = std::move(data);
    std::vector<uint8_t> packet = link::EncodeTm(p);
    if (has_site_ && !in_contact_ && !ground_side) {
      if (store_.size() == store_capacity_) {
        store_.pop_front();
        ++store_dropped_;
      }
      store_.push_back(std::move(packet));
      ++stored_;
      return;
    }
    Downlink(packet);
  }
  void Downlink(const std::vector<uint8_t>& packet) {
    if (udp_.Send(packet)) {
      ++tm_sent_;
    } else {
      ++tm_failures_;   // nobody listening on the TM port (ECONNREFUSED): the ground system is not up
    }
  }
  void Verify(uint8_t subtype, uint32_t request_id, uint16_t destination, FailureCode code = FailureCode::kNone,
              const std::string& text = "") {
    Tm(link::kServiceVerification, subtype, link::VerificationData(request_id, code, text), destination);
  }
  void Refuse(uint32_t request_id, uint16_t destination, FailureCode code, const std::string& text) {
    ++refused_;
    spdlog::warn("{}: t = {:.1f} s: TC 0x{:08x} refused ({}): {}", name(), now_ns_ * 1e-9, request_id,
                 link::FailureCodeName(code), text);
    Verify(2, request_id, destination, code, text);
    Tm(link::kServiceEvent, 2, link::EventData(link::kEventTcRefused, request_id, code, text));
  }

  void OnDatagram(const std::vector<uint8_t>& d) {
    const link::TcCheck c = link::CheckTc(d.data(), d.size(), apid_);
    if (c.silent) {
      ++silent_;
      spdlog::debug("{}: datagram ignored: {}", name(), c.reason);
      return;
    }
    ++received_;
    if (!c.ok) return Refuse(c.request_id, 0, c.code, c.reason);
    const link::TcPacket& p = c.packet;
    const uint16_t src = p.source_id;
    if (p.service == link::kServiceTest && p.subtype == 1) {
      if (!p.app_data.empty()) return Refuse(c.request_id, src, FailureCode::kApplicationData, "TC(17,1) carries no application data");
      if (p.ack_flags & link::kAckAcceptance) Verify(1, c.request_id, src);
      if (p.ack_flags & link::kAckStart) Verify(3, c.request_id, src);
      Tm(link::kServiceTest, 2, {}, src);
      if (p.ack_flags & link::kAckCompletion) Verify(7, c.request_id, src);
      return;
    }
    if (p.service == link::kServiceSpacecraft) {
      const link::CommandDecode k = link::DecodeCommandData(p.subtype, p.app_data);
      if (k.code != FailureCode::kNone) return Refuse(c.request_id, src, k.code, k.reason);
      Sent s;
      s.request_id = c.request_id;
      s.ack_flags = p.ack_flags;
      s.source_id = src;
      Send(k.frame, now_ns_ + lead_ns_, std::move(s));
      return;
    }
    if (p.service == link::kServiceScheduling && p.subtype == 4) return Insert(c, p);
    if (p.service == link::kServiceScheduling && (p.subtype == 1 || p.subtype == 2 || p.subtype == 3 || p.subtype == 9)) {
      if (!p.app_data.empty()) {
        return Refuse(c.request_id, src, FailureCode::kApplicationData,
                      "TC(11," + std::to_string(p.subtype) + ") carries no application data (" + std::to_string(p.app_data.size()) + " octets came)");
      }
      if (p.ack_flags & link::kAckAcceptance) Verify(1, c.request_id, src);
      if (p.ack_flags & link::kAckStart) Verify(3, c.request_id, src);
      if (p.subtype == 1 || p.subtype == 2) {
        release_enabled_ = p.subtype == 1;
        Event(release_enabled_ ? link::kEventScheduleReleaseEnabled : link::kEventScheduleReleaseDisabled,
              std::string("release ") + (release_enabled_ ? "enabled" : "disabled") + ", " + std::to_string(schedule_.size()) +
                  " activities held",
              c.request_id);
      } else if (p.subtype == 3) {   // ECSS-E-ST-70-41C 6.11.4.4: every activity deleted, release disabled
        const size_t n = schedule_.size();
        deleted_ += n;
        schedule_.clear();
        release_enabled_ = false;
        Event(link::kEventScheduleReset, std::to_string(n) + " activities deleted, release disabled", c.request_id);
      } else {
        std::vector<link::ScheduledActivity> pending;
        for (const auto& [t, a] : schedule_) pending.push_back({a.release, a.packet});
        Tm(link::kServiceScheduling, 10, link::EncodeActivities(pending), src);
      }
      if (p.ack_flags & link::kAckCompletion) Verify(7, c.request_id, src);
      return;
    }
    Refuse(c.request_id, src, FailureCode::kUnknownService,
           "TC(" + std::to_string(p.service) + "," + std::to_string(p.subtype) + ") is not a service this link implements "
           "(docs/ground-link.md lists them)");
  }

  // TC(11,4): every activity checked first (all or none are inserted), then each held in the schedule.
  void Insert(const link::TcCheck& c, const link::TcPacket& p) {
    const link::ActivitiesDecode a = link::DecodeActivities(p.app_data);
    if (a.code != FailureCode::kNone) return Refuse(c.request_id, p.source_id, a.code, a.reason);
    if (schedule_.size() + a.activities.size() > capacity_) {
      return Refuse(c.request_id, p.source_id, FailureCode::kQueueFull,
                    "TC(11,4): " + std::to_string(a.activities.size()) + " activities do not fit: the schedule holds " +
                        std::to_string(schedule_.size()) + " of schedule_capacity " + std::to_string(capacity_));
    }
    std::vector<Activity> checked;
    for (size_t i = 0; i < a.activities.size(); ++i) {
      const auto& act = a.activities[i];
      const std::string which = "TC(11,4) activity " + std::to_string(i + 1) + " of " + std::to_string(a.activities.size()) + ": ";
      const link::TcCheck inner = link::CheckTc(act.packet.data(), act.packet.size(), apid_);
      if (!inner.ok) {
        return Refuse(c.request_id, p.source_id, inner.silent ? FailureCode::kApplicationData : inner.code, which + inner.reason);
      }
      if (inner.packet.service != link::kServiceSpacecraft) {
        return Refuse(c.request_id, p.source_id, FailureCode::kUnknownService,
                      which + "TC(" + std::to_string(inner.packet.service) + "," + std::to_string(inner.packet.subtype) +
                          ") cannot be time-tagged: only the spacecraft's telecommands, TC(128,x)");
      }
      const link::CommandDecode k = link::DecodeCommandData(inner.packet.subtype, inner.packet.app_data);
      if (k.code != FailureCode::kNone) return Refuse(c.request_id, p.source_id, k.code, which + k.reason);
      const int64_t t = SimNsOf(act.release_time);
      if (t - release_lead_ns_ <= now_ns_) {
        return Refuse(c.request_id, p.source_id, FailureCode::kReleaseTime,
                      which + "release time " + std::to_string(link::SecondsFromCuc(act.release_time)) + " s TAI (sim t = " +
                          std::to_string(t * 1e-9) + " s) is not more than release_lead_s = " + std::to_string(release_lead_ns_ * 1e-9) +
                          " s after on-board time (t = " + std::to_string(now_ns_ * 1e-9) + " s)");
      }
      Activity x;
      x.request.request_id = inner.request_id;
      x.request.ack_flags = inner.packet.ack_flags;
      x.request.source_id = inner.packet.source_id;
      x.request.exec_time_ns = t;
      x.parent = c.request_id;
      x.release = act.release_time;
      x.packet = act.packet;
      x.frame = k.frame;
      checked.push_back(std::move(x));
    }
    if (p.ack_flags & link::kAckAcceptance) Verify(1, c.request_id, p.source_id);
    if (p.ack_flags & link::kAckStart) Verify(3, c.request_id, p.source_id);
    for (Activity& x : checked) {
      spdlog::info("{}: t = {:.1f} s: TC 0x{:08x} activity {} held for release at t = {:.1f} s", name(), now_ns_ * 1e-9,
                   x.parent, link::TcName(x.frame.command), x.request.exec_time_ns * 1e-9);
      const int64_t t = x.request.exec_time_ns;
      schedule_.emplace(t, std::move(x));   // equal times keep their insertion order
    }
    inserted_ += checked.size();
    if (p.ack_flags & link::kAckCompletion) Verify(7, c.request_id, p.source_id);
  }

  // The activities due (release time within `release_lead_s`): sent to the FSW to be executed at their
  // release time; with release disabled, deleted instead (a time-tagged burn must not fire late) and reported.
  void Release() {
    while (!schedule_.empty() && schedule_.begin()->first - release_lead_ns_ <= now_ns_) {
      Activity x = std::move(schedule_.begin()->second);
      schedule_.erase(schedule_.begin());
      if (release_enabled_) {
        ++released_;
        Send(x.frame, x.request.exec_time_ns, x.request);
        continue;
      }
      ++not_released_;
      const std::string why = std::string(link::TcName(x.frame.command)) + " due at t = " + std::to_string(x.request.exec_time_ns * 1e-9) +
                              " s not released: the schedule's release is disabled (TC(11,2) or TC(11,3)); deleted";
      Verify(4, x.request.request_id, x.request.source_id, FailureCode::kScheduleDisabled, why);
      Event(link::kEventActivityNotReleased, why, x.request.request_id, FailureCode::kScheduleDisabled);
    }
  }

  // The schedule structure's values, from the schedule itself (at each report).
  void SchedulePoints() {
    points_["link.schedule.release_enabled"] = release_enabled_ ? 1 : 0;
    points_["link.schedule.capacity"] = static_cast<double>(capacity_);
    points_["link.schedule.activities"] = static_cast<double>(schedule_.size());
    points_["link.schedule.inserted"] = static_cast<double>(inserted_);
    points_["link.schedule.released"] = static_cast<double>(released_);
    points_["link.schedule.not_released"] = static_cast<double>(not_released_);
    points_["link.schedule.deleted"] = static_cast<double>(deleted_);
    points_["link.schedule.next_release"] =
        schedule_.empty() ? std::nan("") : link::SecondsFromCuc(schedule_.begin()->second.release);
  }

  void Send(link::TcFrame f, int64_t exec_time_ns, Sent s) {
    f.sequence_number = next_sequence_++;
    f.exec_time_ns = exec_time_ns;
    f.crc32 = link::TelecommandCrc32(f);
    msg::Telecommand tc;
    tc.sequence_number(f.sequence_number);
    tc.command(static_cast<msg::TelecommandId>(f.command));
    tc.exec_time_ns(f.exec_time_ns);
    tc.args().assign(f.args.begin(), f.args.end());
    tc.crc32(f.crc32);
    tc_out_->Write(tc);
    ++sent_;
    s.exec_time_ns = exec_time_ns;
    spdlog::info("{}: t = {:.1f} s: TC 0x{:08x} -> telecommand #{} {} for t = {:.1f} s", name(), now_ns_ * 1e-9, s.request_id,
                 f.sequence_number, link::TcName(f.command), exec_time_ns * 1e-9);
    sent_by_sequence_[f.sequence_number] = std::move(s);
  }

  void OnAck(const msg::TelecommandAck& a) {
    auto it = sent_by_sequence_.find(a.sequence_number());
    if (it == sent_by_sequence_.end()) return;   // another sender's telecommand (the planner's, an operator's)
    Sent& s = it->second;
    const std::string reason = a.reason().to_string();
    if (!s.accepted && !a.executed()) {   // the verdict on reception
      if (a.accepted()) {
        s.accepted = true;
        if (s.ack_flags & link::kAckAcceptance) Verify(1, s.request_id, s.source_id);
      } else {
        Refuse(s.request_id, s.source_id, CodeOfNack(reason), reason);
        sent_by_sequence_.erase(it);
      }
      return;
    }
    // The report at execution.
    if (a.executed()) {
      if (s.ack_flags & link::kAckStart) Verify(3, s.request_id, s.source_id);
      if (s.ack_flags & link::kAckCompletion) Verify(7, s.request_id, s.source_id);
      Tm(link::kServiceEvent, 1, link::EventData(link::kEventTcExecuted, s.request_id, FailureCode::kNone, reason));
    } else {
      Verify(4, s.request_id, s.source_id, FailureCode::kExecutionFailed, reason);
      Tm(link::kServiceEvent, 3, link::EventData(link::kEventTcExecutionFailed, s.request_id, FailureCode::kExecutionFailed, reason));
    }
    sent_by_sequence_.erase(it);
  }

  void Event(uint16_t id, const std::string& text, uint32_t request_id = 0, FailureCode code = FailureCode::kNone,
             bool ground_side = false) {
    const link::EventDefinition* e = link::FindEvent(id);
    spdlog::info("{}: t = {:.1f} s: event {}: {}", name(), now_ns_ * 1e-9, e->name, text);
    Tm(link::kServiceEvent, e->subtype, link::EventData(id, request_id, code, text), 0, ground_side);
  }

  // ---------------------------------------------------------------- the site's contacts
  // In contact: the newest truth's spacecraft above the mask, seen from the site with the Earth's rotation.
  void UpdateContact() {
    const msg::PlantTruth* newest = nullptr;
    for (const auto& t : truth_->samples()) {
      if (!newest || t.header().sim_time_ns() >= newest->header().sim_time_ns()) newest = &t;
    }
    if (!newest) return;
    const int64_t t_ns = newest->header().sim_time_ns();
    const astro::Vec3 p_NB_N{newest->p_NB_N()[0], newest->p_NB_N()[1], newest->p_NB_N()[2]};
    elevation_ = ground::LookAnglesOf(site_, epoch_.Gmst(t_ns), p_NB_N).elevation;
    const bool up = elevation_ >= site_.elevation_mask_deg * M_PI / 180;
    if (up == in_contact_ && have_contact_state_) return;
    have_contact_state_ = true;
    char text[96];
    std::snprintf(text, sizeof text, "elevation %.2f deg, mask %.1f deg", elevation_ * 180 / M_PI, site_.elevation_mask_deg);
    if (!up) {
      if (in_contact_) {
        contact_ns_ += now_ns_ - aos_ns_;
        Event(link::kEventContactLost, text, 0, FailureCode::kNone, true);
      }
      in_contact_ = false;
      return;
    }
    in_contact_ = true;
    aos_ns_ = now_ns_;
    ++contacts_;
    Event(link::kEventContactAcquired, std::string(text) + ": " + std::to_string(store_.size()) + " stored TM and " +
                                           std::to_string(waiting_.size()) + " waiting TC follow", 0, FailureCode::kNone, true);
    while (!store_.empty()) {   // the on-board store, oldest first
      Downlink(store_.front());
      store_.pop_front();
    }
    std::deque<std::vector<uint8_t>> waiting;
    waiting.swap(waiting_);
    for (const auto& d : waiting) OnDatagram(d);   // the ground station's queue, in the order it came
  }

  // A datagram out of contact: held by the ground station for the next contact (another APID's is not ours).
  void Wait(std::vector<uint8_t> d) {
    if (d.size() < link::kPrimaryHeaderOctets || link::ReadPrimaryHeader(d.data()).apid != apid_) {
      ++silent_;
      return;
    }
    const uint32_t id = link::RequestIdOf(d.data());
    char text[160];
    if (waiting_.size() == waiting_capacity_) {
      ++waiting_dropped_;
      std::snprintf(text, sizeof text, "not in contact (elevation %.2f deg, mask %.1f deg) and %zu TC already wait "
                    "(tc_waiting_capacity): dropped", elevation_ * 180 / M_PI, site_.elevation_mask_deg, waiting_.size());
      Event(link::kEventTcWaitingForContact, text, id, FailureCode::kQueueFull, true);
      return;
    }
    waiting_.push_back(std::move(d));
    ++waited_;
    std::snprintf(text, sizeof text, "not in contact (elevation %.2f deg, mask %.1f deg): held for the next contact, %zu waiting",
                  elevation_ * 180 / M_PI, site_.elevation_mask_deg, waiting_.size());
    Event(link::kEventTcWaitingForContact, text, id, FailureCode::kNotInContact, true);
  }

  // The FSW's telemetry: kept for housekeeping; its mode and burn count give events.
  void OnTelemetry(const msg::FswTelemetry& t) {
    for (const auto& p : t.points()) points_[p.name().to_string()] = p.value();
    const auto mode = points_.find("mode"), burns = points_.find("burns_started");
    if (mode != points_.end()) {
      const int m = static_cast<int>(mode->second);
      if (have_mode_ && m != mode_) {
        Event(link::kEventModeChanged, std::string("mode ") + ModeName(mode_) + " -> " + ModeName(m));
        if (mode_ == static_cast<int>(fsw::OrbitMode::kBurning)) Event(link::kEventBurnEnded, "burn ended");
      }
      mode_ = m;
      have_mode_ = true;
    }
    if (burns != points_.end()) {
      const double n = burns->second;
      if (have_burns_ && n > burns_) Event(link::kEventBurnStarted, "burn " + std::to_string(static_cast<long>(n)) + " started");
      burns_ = n;
      have_burns_ = true;
    }
  }
  static const char* ModeName(int m) {
    return m >= 0 && m <= static_cast<int>(fsw::OrbitMode::kBurning) ? fsw::OrbitModeName(static_cast<fsw::OrbitMode>(m)) : "unknown";
  }

  void OnDeviceHealth(const msg::DeviceFailureStatus& h) {
    if (!h.accepted()) return;   // a refused change changed nothing
    auto point = health_point_of_device_.find(h.device().to_string());
    if (point != health_point_of_device_.end()) points_[point->second] = static_cast<double>(HealthFromMsg(h.health()));
    const std::string text = h.device().to_string() + ": " + devices::HealthName(HealthFromMsg(h.health()));
    Event(h.health() == msg::HEALTH_NOMINAL  ? link::kEventDeviceRecovered
          : h.health() == msg::HEALTH_FAILED ? link::kEventDeviceFailed
                                             : link::kEventDeviceDegraded,
          text);
  }

  void Housekeeping(const link::HousekeepingStructure& h) {
    if (h.id == link::kStructureSchedule) SchedulePoints();
    link::OctetWriter w;
    w.U16(h.id);
    for (const auto& p : h.parameters) {
      auto it = points_.find(p.point);
      w.F64(it == points_.end() ? std::nan("") : it->second);
    }
    Tm(link::kServiceHousekeeping, 25, w.bytes());
  }

  astro::Epoch epoch_;
  uint16_t apid_ = 100;
  int tc_port_ = 10025, tm_port_ = 10015;
  int64_t poll_ns_ = 0, lead_ns_ = 0, release_lead_ns_ = 0, now_ns_ = 0;
  std::vector<Periodic> hk_;
  size_t capacity_ = 1024;
  bool release_enabled_ = true;
  std::multimap<int64_t, Activity> schedule_;   // by release time (sim ns)
  std::map<std::string, std::string> health_point_of_device_;
  int leap_seconds_ = 37;
  uint32_t next_sequence_ = 1;
  uint16_t tm_sequence_ = 0;
  std::map<std::pair<uint8_t, uint8_t>, uint16_t> counters_;
  std::map<uint32_t, Sent> sent_by_sequence_;
  std::map<std::string, double> points_;
  int mode_ = 0;
  double burns_ = 0;
  bool have_mode_ = false, have_burns_ = false;
  link::LoopbackUdp udp_;
  // The site (optional) and its contacts.
  bool has_site_ = false, in_contact_ = false, have_contact_state_ = false;
  ground::GroundSite site_;
  double elevation_ = 0;
  int64_t aos_ns_ = 0, contact_ns_ = 0;
  size_t store_capacity_ = 10000, waiting_capacity_ = 1000;
  std::deque<std::vector<uint8_t>> store_, waiting_;
  uint64_t contacts_ = 0, waited_ = 0, waiting_dropped_ = 0, stored_ = 0, store_dropped_ = 0;
  uint64_t received_ = 0, refused_ = 0, silent_ = 0, sent_ = 0, inserted_ = 0, released_ = 0, not_released_ = 0, deleted_ = 0,
           tm_sent_ = 0, tm_failures_ = 0;
  Output<msg::Telecommand>* tc_out_;
  Input<msg::TelecommandAck>* acks_;
  Input<msg::FswTelemetry>* telemetry_;
  Input<msg::DeviceFailureStatus>* health_;
  Input<msg::PlantTruth>* truth_;
};

}  // namespace

const runtime::PortTable& CcsdsLinkPorts() {
  static const runtime::PortTable table = {
      runtime::OutPort<msg::Telecommand>("tc", topics::kTelecommand, QosKind::kCommand),
      runtime::InPort<msg::TelecommandAck>("acks", topics::kTelecommandAck, QosKind::kCommand),
      runtime::InPort<msg::FswTelemetry>("telemetry", topics::kFswTelemetry),
      runtime::InPort<msg::DeviceFailureStatus>("device_health", topics::kDeviceFailureStatus, QosKind::kCommand),
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),   // the contacts of a `site`
  };
  return table;
}

CcsdsLinkEnds CcsdsLinkEndsOf(const runtime::ConfigReader& r, const runtime::NodeSpec& spec) {
  CcsdsLinkEnds e;
  e.node = spec.name;
  e.spacecraft_id = spec.spacecraft_id;
  e.apid = static_cast<uint16_t>(r.Integer("apid", 0, link::kApidMax - 1, link::DefaultApid(spec.spacecraft_id)));
  e.tc_port = static_cast<int>(r.Integer("tc_port", 1024, 65535, link::kDefaultTcPort));
  e.tm_port = static_cast<int>(r.Integer("tm_port", 1024, 65535, link::kDefaultTmPort));
  e.leap_seconds = static_cast<int>(r.Integer("leap_seconds", 0, 100, 37));
  return e;
}

CcsdsLinkEnds FindCcsdsLink(const runtime::Scenario& sc, uint16_t spacecraft_id) {
  const runtime::NodeSpec* found = nullptr;
  for (const auto& n : sc.nodes) {
    if (n.kind != "ccsds_link" || (spacecraft_id != 0 && n.spacecraft_id != spacecraft_id)) continue;
    if (found) {
      throw std::runtime_error(sc.file + ": two ccsds_link nodes ('" + found->name + "', '" + n.name + "')" +
                               (spacecraft_id ? " for spacecraft " + std::to_string(spacecraft_id) : ""));
    }
    found = &n;
  }
  if (!found) {
    throw std::runtime_error(sc.file + ": the scenario has no ccsds_link node" +
                             (spacecraft_id ? " for spacecraft " + std::to_string(spacecraft_id) : "") + " (docs/ground-link.md)");
  }
  return CcsdsLinkEndsOf(NodeConfig(*found, sc), *found);
}

std::unique_ptr<Node> MakeCcsdsLinkNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<CcsdsLinkNode>(spec, scenario);
}

}  // namespace satsim::nodes
