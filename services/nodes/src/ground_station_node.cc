// Paper 002's ground station in the loop (docs/ground.md): hears the FSW's telemetry, plans the orbit
// corrections with the planner library every cycle from the downlinked orbit, uplinks them as
// time-tagged telecommands and follows their ACKs. It also relays an operator's telecommands
// (`satsim-ground uplink PLAN` publishes them on satsim/ground/uplink from outside the scenario).
//
// Planning as SimulateMaintenance does (the library reference): at t = 0, cycle, 2 cycle, ... from the
// state at t, the burns starting within [t, t + cycle) are uplinked; the next cycle plans again.
//
// Without a `site`, the link is always up (the contacts of the single-spacecraft scenario, on a fixed
// grid). With a `site` (docs/ground.md, "The ground station as a place") the station is a place with one
// antenna: it predicts each spacecraft's visibility windows from its downlinked orbit, schedules its
// contacts (site.h's rule), and the link is up only in an acquired contact — the spacecraft above the
// mask in the plant's truth, checked at the contact's start and at every step within it. Telemetry and
// ACKs are heard only then, telecommands wait for their spacecraft's next contact. In a fleet the station
// is a shared node serving every spacecraft, each planned from its own downlinked telemetry.
//
// With `link: ccsds` the station speaks through the spacecraft's CCSDS/PUS-C ground link (its ccsds_link
// node, docs/ground-link.md) instead of `satsim/tc`: each step's telecommands go as one TC(11,4) of
// time-tagged activities over UDP, and the link's TM(1,x) reports are its ACKs. The downlinked orbit stays
// the FSW's telemetry topic.
#include <spdlog/spdlog.h>

#include <cmath>
#include <deque>
#include <map>
#include <set>

#include "maintenance_nodes.h"
#include "satsim/astro/constants.h"
#include "satsim/astro/kepler.h"
#include "satsim/ground/site.h"
#include "satsim/ground/telecommand_plan.h"
#include "satsim/link/loopback_udp.h"
#include "satsim/link/pus.h"
#include "satsim/link/telecommand_frame.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/files.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;

namespace {

int64_t Ns(double s) { return static_cast<int64_t>(std::llround(s * 1e9)); }

// One contact of the schedule and what became of it.
struct Contact {
  uint32_t id = 0;
  uint16_t spacecraft_id = 0;
  int64_t start_ns = 0, end_ns = 0;
  enum State { kScheduled, kUp, kMissed, kLost, kEnded } state = kScheduled;
  int64_t up_until_ns = 0;    // the link was confirmed up until here (its last check)
  uint32_t uplinked = 0, downlinked = 0;
  double elevation_start = 0;
};

// One spacecraft the station serves: its maintenance, what it knows of its orbit, what waits for it.
struct Served {
  std::string name;           // "" for a single spacecraft's scenario
  uint16_t id = 1;
  MaintenanceSetup setup;
  ground::MaintenanceReference ref;
  astro::OrbitState orbit;    // the latest downlinked orbit (or the launch elements before any)
  int64_t orbit_t_ns = 0;
  bool have_orbit = false;
  uint32_t next_sequence = 1;
  int64_t next_plan_ns = 0;   // when its next planning cycle starts
  std::vector<ground::PlannedBurn> committed;   // every burn uplinked (or queued), in time order
  std::deque<msg::Telecommand> pending;   // waiting for a contact (with a site)
  std::set<uint32_t> operators;           // the sequence numbers in `pending` that are an operator's (relayed)
  bool have_truth = false;
  int64_t truth_t_ns = 0;
  astro::Vec3 p_NB_N_truth = astro::Vec3::Zero();
  double last_contact_end = -std::numeric_limits<double>::infinity();
  uint64_t plans = 0, planned_burns = 0, sent = 0, relayed = 0, acked = 0, nacked = 0, executed = 0,
           execution_failures = 0, contacts = 0, missed = 0, lost = 0, heard = 0, unheard = 0, expired = 0,
           refused_immediate = 0;
  double planned_dv = 0, contact_time = 0;
  // On the CCSDS link (`link: ccsds`): its ends, the socket, this step's telecommands, the requests sent.
  CcsdsLinkEnds link;
  std::unique_ptr<link::LoopbackUdp> udp;
  uint16_t pus_count = 0;
  std::vector<link::TcFrame> batch;
  std::map<uint32_t, std::vector<uint32_t>> insertions;   // a TC(11,4)'s request ID -> its activities' IDs
  std::map<uint32_t, std::string> activities;       // an activity's request ID -> what it is
  uint64_t link_packets = 0, link_send_failures = 0, link_tm = 0;
};

class GroundStationNode final : public Node {
 public:
  GroundStationNode(const NodeSpec& spec, const Scenario& sc)
      : Node(spec.name, spec.spacecraft_id), epoch_(astro::Epoch::FromIsoUtc(sc.epoch_utc)), duration_ns_(sc.duration_ns) {
    ConfigReader r = NodeConfig(spec, sc);
    for (const char* k : {"planner", "cycle_days", "maintenance"}) r.Has(k);   // read by ReadMaintenanceSetup
    contact_ns_ = Ns(r.Number("contact_period_s", 1.0, 86400.0, 3600.0));
    // An operator's telecommands are read at the station's steps (a sample does not wake a node): with a poll the
    // station also steps on this grid, so that they are judged — and an immediate one refused — within it.
    operator_poll_ns_ = Ns(r.Number("operator_poll_s", 0.0, 86400.0, 0.0));
    const uint32_t first_sequence = static_cast<uint32_t>(r.Integer("first_sequence", 1, 1000000000, 1));
    via_link_ = r.Choice("link", {"dds", "ccsds"}, "dds") == "ccsds";
    if (r.Has("site")) {
      const ConfigReader s = r.Child("site");
      site_ = ReadGroundSite(s);
      s.Finish();
      const ConfigReader x = r.OptionalChild("schedule");
      rule_.min_contact = x.Number("min_contact_s", 1.0, 86400.0, 600.0);
      rule_.max_contact = x.Number("max_contact_s", rule_.min_contact, 7 * 86400.0, 3 * 3600.0);
      rule_.changeover = x.Number("changeover_s", 0.0, 86400.0, 120.0);
      horizon_ns_ = Ns(x.Number("horizon_h", 1.0, 24.0 * 30, 24.0) * 3600);
      sample_s_ = x.Number("sample_s", 1.0, 3600.0, 60.0);
      uplink_margin_ns_ = Ns(x.Number("uplink_margin_s", 0.0, 86400.0, 3600.0));
      guard_s_ = x.Number("guard_s", 0.0, 3600.0, 60.0);
      x.Finish();
      has_site_ = true;
    } else if (r.Has("schedule")) {
      r.Fail("schedule", "is given without a `site`: contacts are scheduled only for a ground station that is a place");
    }
    r.Finish();
    // The spacecraft served: the scenario's one, or every spacecraft of a fleet.
    if (sc.fleet()) {
      if (!has_site_) r.Fail("site", "is missing: a fleet's ground station is a place with one antenna (docs/ground.md)");
      for (const SpacecraftSpec& c : sc.spacecraft) AddServed(c.name, c.id, ReadMaintenanceSetup(sc, c.name));
    } else {
      AddServed("", spec.spacecraft_id, ReadMaintenanceSetup(sc));
    }
    for (Served& s : served_) {
      s.next_sequence = first_sequence;
      if (via_link_) s.link = FindCcsdsLink(sc, s.id);   // (its fields are checked by the link node itself)
    }
    planner_ = served_.front().setup.planner;
    cycle_ns_ = Ns(served_.front().setup.cycle);
    telemetry_ = &DeclareInput<msg::FswTelemetry>(GroundStationPorts(), "telemetry");
    acks_ = &DeclareInput<msg::TelecommandAck>(GroundStationPorts(), "acks");
    uplink_ = &DeclareInput<msg::Telecommand>(GroundStationPorts(), "uplink");
    uplink_->AcceptExternal();
    uplink_immediate_ = &DeclareInput<msg::Telecommand>(GroundStationPorts(), "uplink_immediate");
    uplink_immediate_->AcceptExternal();
    truth_ = &DeclareInput<msg::PlantTruth>(GroundStationPorts(), "truth");
    tc_out_ = &DeclareOutput<msg::Telecommand>(GroundStationPorts(), "tc");
    plan_out_ = &DeclareOutput<msg::CorrectionPlan>(GroundStationPorts(), "plan");
    contact_out_ = &DeclareOutput<msg::GroundContact>(GroundStationPorts(), "contact");
    uplink_status_out_ = &DeclareOutput<msg::UplinkStatus>(GroundStationPorts(), "uplink_status");
  }

  void Initialize(const InitContext& init) override {
    for (Served& s : served_) {
      if (via_link_) {
        s.udp = std::make_unique<link::LoopbackUdp>();
        s.udp->Open(s.link.tm_port, s.link.tc_port, "ground station '" + name() + "': the tm_port of ccsds_link '" + s.link.node + "'");
        spdlog::info("ground: {}telecommands through ccsds_link '{}' (APID {}): TC to 127.0.0.1:{}, its TM on 127.0.0.1:{}", Prefix(s),
                     s.link.node, s.link.apid, s.link.tc_port, s.link.tm_port);
      }
      const astro::CartesianState c = astro::ElementsToCartesian(s.setup.initial, constants::kEgm96_Mu);
      s.ref = ground::ReferenceOf(epoch_, {c.p_NB_N, c.v_NB_N, s.setup.mass}, s.setup.config);
      s.orbit = {c.p_NB_N, c.v_NB_N, s.setup.mass};   // the launch elements, until the first downlink
      if (planner_ != "none" && s.setup.config.thrust <= 0) {
        throw std::invalid_argument("ground station '" + name() + "': spacecraft " + Label(s) +
                                    " has no thruster (thrust_N) to plan burns for; planner: none serves it without planning");
      }
      spdlog::info("ground: {}planner '{}', cycle {:.1f} days, h_pi band [{:.0f}, {:.0f}] km, |RAAN-drift deviation| <= {:.2f} deg, "
                   "nominal drift {:.5f} deg/day",
                   s.name.empty() ? "" : s.name + ": ", planner_, s.setup.cycle / 86400, s.setup.config.hp_min_km,
                   s.setup.config.hp_max_km, s.setup.config.raan_dev_max_deg, s.ref.rate * 180 / M_PI * 86400);
    }
    if (has_site_) {
      spdlog::info("ground: site {:.4f} deg N, {:.4f} deg E, {:.0f} m, mask {:.1f} deg, one antenna; contacts of {:.0f} s to "
                   "{:.0f} s, {:.0f} s changeover, scheduled {:.0f} h ahead",
                   site_.latitude_deg, site_.longitude_deg, site_.height_m, site_.elevation_mask_deg, rule_.min_contact,
                   rule_.max_contact, rule_.changeover, horizon_ns_ * 1e-9 / 3600);
      if (!init.out_dir.empty()) {
        visibility_csv_ = OutputFile(init.out_dir + "/visibility.csv");
        visibility_csv_.Printf("spacecraft,predicted_at_s,aos_s,los_s,duration_s,max_elevation_deg\n");
        contacts_csv_ = OutputFile(init.out_dir + "/contacts.csv");
        contacts_csv_.Printf("contact,spacecraft,start_s,end_s,outcome,link_until_s,elevation_start_deg,uplinked,downlinked\n");
        uplinks_csv_ = OutputFile(init.out_dir + "/uplinks.csv");
        uplinks_csv_.Printf("t_s,spacecraft,contact,sequence,command,exec_time_s,status\n");
      }
    }
  }

  int64_t Step(const StepContext& ctx) override {
    if (via_link_) {
      for (Served& s : served_) PollLink(s);
    }
    const int64_t next = has_site_ ? StepAtSite(ctx) : StepAlwaysInContact(ctx);
    if (via_link_) {
      for (Served& s : served_) FlushLink(ctx, s);
    }
    return next;
  }

  int64_t StepAtSite(const StepContext& ctx) {
    for (const auto& t : truth_->samples()) OnTruth(t);
    if (ctx.t_ns >= next_schedule_ns_) Schedule(ctx);
    AdvanceContacts(ctx);
    for (const auto& a : acks_->samples()) {
      Served* s = Find(a.spacecraft_id());
      if (s && !via_link_ && Heard(*s, a.header().sim_time_ns())) OnAck(*s, a);
    }
    for (const auto& t : telemetry_->samples()) {
      Served* s = Find(t.spacecraft_id());
      if (!s) continue;
      if (Heard(*s, t.header().sim_time_ns())) {
        OnTelemetry(*s, t);
        ++s->heard;
        if (Contact* c = ContactAt(s->id, t.header().sim_time_ns())) ++c->downlinked;
      } else {
        ++s->unheard;
      }
    }
    for (const auto& tc : uplink_->samples()) Relay(ctx, tc, false);
    for (const auto& tc : uplink_immediate_->samples()) Relay(ctx, tc, true);
    for (Served& s : served_) {
      if (s.next_plan_ns == INT64_MAX && s.have_orbit) s.next_plan_ns = ctx.t_ns;   // its first orbit heard
      if (planner_ != "none" && ctx.t_ns >= s.next_plan_ns) Plan(ctx, s);
    }
    UplinkPending(ctx);
    // The next step: a contact's start or end, the checks within a contact, the schedule, the plans.
    int64_t next = next_schedule_ns_;
    for (const Served& s : served_) {
      if (planner_ != "none") next = std::min(next, s.next_plan_ns);
    }
    for (size_t i = first_open_; i < contacts_.size(); ++i) {
      const Contact& c = contacts_[i];
      if (c.state == Contact::kScheduled) {
        next = std::min(next, std::max(c.start_ns, ctx.t_ns + 1));
        break;   // (in time order: later ones start later)
      }
      if (c.state == Contact::kUp) next = std::min({next, c.end_ns, ctx.t_ns + contact_ns_});
    }
    return PolledNext(ctx, next);
  }

  void Finalize(nlohmann::json& m) override {
    if (via_link_) {
      uint64_t packets = 0, failures = 0, tm = 0, unanswered = 0;
      for (Served& s : served_) {
        PollLink(s);
        packets += s.link_packets, failures += s.link_send_failures, tm += s.link_tm, unanswered += s.activities.size();
      }
      m["ground_link_tc_packets"] = packets;
      m["ground_link_send_failures"] = failures;
      m["ground_link_tm_heard"] = tm;
      m["ground_link_activities_unfinished"] = unanswered;   // not executed (or refused) when the run ended
    }
    // A contact still up when the run ends: its row says so (its link time counted to its last check).
    for (size_t i = first_open_; i < contacts_.size(); ++i) {
      Contact& c = contacts_[i];
      if (c.state != Contact::kUp) continue;
      Served& s = *Find(c.spacecraft_id);
      s.contact_time += (c.up_until_ns - c.start_ns) * 1e-9;
      if (contacts_csv_.is_open()) {
        contacts_csv_.Printf("%u,%s,%.3f,%.3f,run_ended,%.3f,%.4f,%u,%u\n", c.id,
                             s.name.empty() ? std::to_string(s.id).c_str() : s.name.c_str(), c.start_ns * 1e-9,
                             c.end_ns * 1e-9, c.up_until_ns * 1e-9, c.elevation_start / constants::kDeg, c.uplinked,
                             c.downlinked);
      }
    }
    uint64_t plans = 0, burns = 0, sent = 0, relayed = 0, acked = 0, nacked = 0, executed = 0, failures = 0,
             contacts = 0, missed = 0, lost = 0, heard = 0, unheard = 0, expired = 0, refused = 0;
    double dv = 0, contact_time = 0;
    for (const Served& s : served_) {
      plans += s.plans, burns += s.planned_burns, sent += s.sent, relayed += s.relayed, acked += s.acked;
      nacked += s.nacked, executed += s.executed, failures += s.execution_failures, contacts += s.contacts;
      missed += s.missed, lost += s.lost, heard += s.heard, unheard += s.unheard, expired += s.expired;
      refused += s.refused_immediate;
      dv += s.planned_dv, contact_time += s.contact_time;
      if (s.name.empty()) continue;
      // A fleet's spacecraft: its own figures, which the summary puts under metrics_by_spacecraft.<name>.
      m[s.name + ".contacts"] = s.contacts;
      m[s.name + ".contacts_missed"] = s.missed;
      m[s.name + ".contact_time_s"] = s.contact_time;
      m[s.name + ".telemetry_heard"] = s.heard;
      m[s.name + ".telecommands_sent"] = s.sent;
      m[s.name + ".telecommands_expired"] = s.expired;
      m[s.name + ".planned_burns"] = s.planned_burns;
      m[s.name + ".acks"] = s.acked;
      m[s.name + ".executed"] = s.executed;
    }
    m["ground_plans"] = plans;
    m["ground_planned_burns"] = burns;
    m["ground_planned_dv_mps"] = dv;
    m["ground_telecommands_sent"] = sent;
    m["ground_telecommands_relayed"] = relayed;
    m["ground_acks"] = acked;
    m["ground_nacks"] = nacked;
    m["ground_executed"] = executed;
    m["ground_execution_failures"] = failures;
    if (!has_site_) return;
    m["contacts"] = contacts;
    m["ground_contacts_missed"] = missed;
    m["ground_contacts_lost"] = lost;
    m["ground_contact_time_s"] = contact_time;
    m["ground_telemetry_heard"] = heard;
    m["ground_telemetry_unheard"] = unheard;
    m["ground_telecommands_expired"] = expired;
    m["ground_telecommands_refused_not_in_contact"] = refused;   // asked immediate out of contact (docs/ground.md)
    m["ground_relays_for_unknown_spacecraft"] = unknown_relays_;   // dropped, each named in a warning
    m["ground_telecommands_waiting"] = [&] {
      uint64_t n = 0;
      for (const Served& s : served_) n += s.pending.size();
      return n;
    }();
    m["ground_visibility_windows"] = windows_;
    for (OutputFile* f : {&visibility_csv_, &contacts_csv_, &uplinks_csv_}) {
      if (f->is_open()) f->Close();
    }
  }

 private:
  void AddServed(const std::string& name, uint16_t id, const MaintenanceSetup& setup) {
    Served s;
    s.name = name;
    s.id = id;
    s.setup = setup;
    served_.push_back(std::move(s));
  }
  static std::string Label(const Served& s) { return s.name.empty() ? std::to_string(s.id) : "'" + s.name + "'"; }
  std::string Prefix(const Served& s) const { return s.name.empty() ? "" : s.name + ": "; }
  Served* Find(uint16_t id) {
    for (Served& s : served_) {
      if (s.id == id) return &s;
    }
    return nullptr;
  }

  // ---------------------------------------------------------------- without a site: always in contact
  int64_t StepAlwaysInContact(const StepContext& ctx) {
    Served& s = served_.front();
    for (const auto& a : acks_->samples()) {
      if (!via_link_) OnAck(s, a);
    }
    for (const auto& t : telemetry_->samples()) OnTelemetry(s, t);
    for (const auto& tc : uplink_->samples()) Relay(ctx, tc, false);
    for (const auto& tc : uplink_immediate_->samples()) Relay(ctx, tc, true);
    if (planner_ != "none" && ctx.t_ns >= s.next_plan_ns) Plan(ctx, s);
    int64_t next = (ctx.t_ns / contact_ns_ + 1) * contact_ns_;   // contacts on a fixed grid
    if (planner_ != "none") next = std::min(next, s.next_plan_ns);
    return PolledNext(ctx, next);
  }

  // `next`, or the operator poll's next grid time when earlier (operator_poll_s > 0).
  int64_t PolledNext(const StepContext& ctx, int64_t next) const {
    if (operator_poll_ns_ <= 0) return next;
    return std::min(next, (ctx.t_ns / operator_poll_ns_ + 1) * operator_poll_ns_);
  }

  // ---------------------------------------------------------------- the place and its antenna
  void OnTruth(const msg::PlantTruth& t) {
    Served* s = Find(t.spacecraft_id());
    if (!s || (s->have_truth && t.header().sim_time_ns() < s->truth_t_ns)) return;
    s->have_truth = true;
    s->truth_t_ns = t.header().sim_time_ns();
    s->p_NB_N_truth = {t.p_NB_N()[0], t.p_NB_N()[1], t.p_NB_N()[2]};
  }

  // The true look angles of spacecraft s now (its latest truth sample, at that sample's time).
  ground::LookAngles TrueLook(const Served& s) const {
    return ground::LookAnglesOf(site_, epoch_.Gmst(s.truth_t_ns), s.p_NB_N_truth);
  }
  bool TrulyInView(const Served& s, const StepContext& ctx) const {
    if (!s.have_truth) return false;
    if (s.truth_t_ns != ctx.t_ns) {
      spdlog::warn("ground: {}truth of t = {:.1f} s at t = {:.1f} s: the link is checked on it", Prefix(s), s.truth_t_ns * 1e-9, ctx.t());
    }
    return TrueLook(s).elevation >= site_.elevation_mask_deg * constants::kDeg;
  }

  // Predicts every spacecraft's windows from what it downlinked and schedules the antenna's next horizon.
  void Schedule(const StepContext& ctx) {
    const double t0 = ctx.t(), t_keep = (ctx.t_ns + horizon_ns_) * 1e-9;
    const double t1 = std::min(t_keep + rule_.max_contact, duration_ns_ * 1e-9);
    std::vector<ground::SpacecraftVisibility> fleet;
    std::map<uint16_t, std::vector<ground::TrajectorySample>> predicted;
    for (Served& s : served_) {
      astro::OrbitPropagator prop(s.setup.config.forces, epoch_, s.orbit, {}, s.orbit_t_ns * 1e-9, false);
      AdvanceWithBurns(prop, s, t0);
      std::vector<ground::TrajectorySample> samples;
      for (double t = t0;; t = std::min(t + sample_s_, t1)) {
        AdvanceWithBurns(prop, s, t);
        samples.push_back({t, prop.state().p_NB_N, prop.state().v_NB_N});
        if (t >= t1) break;
      }
      ground::SpacecraftVisibility v{s.id, ground::FindVisibilityWindows(site_, epoch_, samples, 0.5), s.last_contact_end};
      std::vector<ground::VisibilityWindow> usable;   // the windows less the guard at both ends (not at the horizon's)
      for (const auto& w : v.windows) {
        ground::VisibilityWindow u = w;
        if (!w.starts_in_view) u.aos += guard_s_;
        if (!w.ends_in_view) u.los -= guard_s_;
        if (u.los > u.aos) usable.push_back(u);
        if (w.aos >= t_keep) continue;   // the next schedule predicts it again
        ++windows_;
        msg::GroundContact g;
        g.spacecraft_id(s.id);
        g.event(msg::CONTACT_WINDOW);
        g.start_ns(Ns(w.aos));
        g.end_ns(Ns(w.los));
        g.elevation(w.max_elevation);
        contact_out_->Write(g);
        if (visibility_csv_.is_open()) {
          visibility_csv_.Printf("%s,%.3f,%.3f,%.3f,%.3f,%.4f\n", s.name.empty() ? std::to_string(s.id).c_str() : s.name.c_str(),
                                 t0, w.aos, w.los, w.los - w.aos, w.max_elevation / constants::kDeg);
        }
      }
      v.windows = std::move(usable);
      fleet.push_back(std::move(v));
      predicted[s.id] = std::move(samples);
    }
    const double from = std::max(t0, antenna_free_ * 1e-9);
    size_t added = 0;
    if (from < t1) {
      for (const auto& c : ground::ScheduleContacts(fleet, from, t1, rule_)) {
        if (c.start >= t_keep) break;
        Contact k;
        k.id = static_cast<uint32_t>(contacts_.size() + 1);
        k.spacecraft_id = c.spacecraft_id;
        k.start_ns = std::max(Ns(c.start), ctx.t_ns);
        k.end_ns = Ns(c.end);
        contacts_.push_back(k);
        Find(c.spacecraft_id)->last_contact_end = c.end;
        antenna_free_ = Ns(c.end + rule_.changeover);
        const ground::LookAngles at_start = ground::LookAnglesOf(
            site_, epoch_.Gmst(k.start_ns), ground::InterpolatePosition(predicted[k.spacecraft_id], k.start_ns * 1e-9));
        Publish(k, msg::CONTACT_SCHEDULED, &at_start);   // (predicted: the truth is not the planner's)
        ++added;
      }
    }
    spdlog::info("ground: schedule at t = {:.0f} s ({:.2f} days): {} contacts in the next {:.0f} h", t0, t0 / 86400, added,
                 horizon_ns_ * 1e-9 / 3600);
    next_schedule_ns_ = ctx.t_ns + horizon_ns_;
  }

  // A contact's event with the spacecraft's look angles then: true at its start and end, predicted when
  // scheduled (the IDL's GroundContact).
  void Publish(const Contact& c, msg::ContactEvent event, const ground::LookAngles* look) {
    msg::GroundContact g;
    g.spacecraft_id(c.spacecraft_id);
    g.contact_id(c.id);
    g.event(event);
    g.start_ns(c.start_ns);
    g.end_ns(c.end_ns);
    if (look) {
      g.elevation(look->elevation);
      g.azimuth(look->azimuth);
      g.range(look->range);
    }
    g.uplinked(c.uplinked);
    g.downlinked(c.downlinked);
    contact_out_->Write(g);
  }

  // The contacts' state at this step: acquired or missed at the start, lost or ended later.
  void AdvanceContacts(const StepContext& ctx) {
    for (size_t i = first_open_; i < contacts_.size(); ++i) {
      Contact& c = contacts_[i];
      Served& s = *Find(c.spacecraft_id);
      if (c.state == Contact::kScheduled && ctx.t_ns >= c.start_ns) {
        if (ctx.t_ns >= c.end_ns) {
          Close(c, s, Contact::kMissed, "the run stepped past it");
        } else if (TrulyInView(s, ctx)) {
          c.state = Contact::kUp;
          c.up_until_ns = ctx.t_ns;
          c.elevation_start = TrueLook(s).elevation;
          ++s.contacts;
          spdlog::info("ground: contact {} with {} acquired at t = {:.0f} s, elevation {:.1f} deg, until t = {:.0f} s", c.id,
                       Label(s), ctx.t(), c.elevation_start / constants::kDeg, c.end_ns * 1e-9);
          const ground::LookAngles now = TrueLook(s);
          Publish(c, msg::CONTACT_ACQUIRED, &now);
        } else {
          c.elevation_start = s.have_truth ? TrueLook(s).elevation : 0;
          Close(c, s, Contact::kMissed, "below the mask in truth at its start");
        }
      } else if (c.state == Contact::kUp) {
        if (!TrulyInView(s, ctx)) {
          Close(c, s, Contact::kLost, "below the mask in truth before its end");
        } else {
          c.up_until_ns = std::min(ctx.t_ns, c.end_ns);
          if (ctx.t_ns >= c.end_ns) Close(c, s, Contact::kEnded, "");
        }
      }
    }
    while (first_open_ < contacts_.size() && contacts_[first_open_].state != Contact::kScheduled &&
           contacts_[first_open_].state != Contact::kUp) {
      ++first_open_;
    }
  }

  void Close(Contact& c, Served& s, Contact::State state, const char* why) {
    c.state = state;
    msg::ContactEvent e = msg::CONTACT_ENDED;
    const char* outcome = "ended";
    if (state == Contact::kMissed) {
      e = msg::CONTACT_MISSED, outcome = "missed";
      ++s.missed;
    } else if (state == Contact::kLost) {
      e = msg::CONTACT_LOST, outcome = "lost";
      ++s.lost;
    }
    if (state != Contact::kMissed) s.contact_time += (c.up_until_ns - c.start_ns) * 1e-9;
    if (*why) spdlog::warn("ground: contact {} with {} {}: {}", c.id, Label(s), outcome, why);
    const ground::LookAngles now = s.have_truth ? TrueLook(s) : ground::LookAngles{};
    Publish(c, e, s.have_truth ? &now : nullptr);
    if (contacts_csv_.is_open()) {
      contacts_csv_.Printf("%u,%s,%.3f,%.3f,%s,%.3f,%.4f,%u,%u\n", c.id, s.name.empty() ? std::to_string(s.id).c_str() : s.name.c_str(),
                           c.start_ns * 1e-9, c.end_ns * 1e-9, outcome, state == Contact::kMissed ? 0.0 : c.up_until_ns * 1e-9,
                           c.elevation_start / constants::kDeg, c.uplinked, c.downlinked);
    }
  }

  // The acquired contact of spacecraft `id` whose confirmed link holds sim time t_ns (nullptr: none).
  Contact* ContactAt(uint16_t id, int64_t t_ns) {
    for (size_t i = contacts_.size(); i-- > 0;) {
      Contact& c = contacts_[i];
      if (c.spacecraft_id != id || c.state == Contact::kScheduled || c.state == Contact::kMissed) continue;
      if (c.start_ns <= t_ns && t_ns <= c.up_until_ns) return &c;
      if (c.end_ns < t_ns) return nullptr;   // (earlier contacts end earlier)
    }
    return nullptr;
  }
  bool Heard(const Served& s, int64_t t_ns) { return ContactAt(s.id, t_ns) != nullptr; }

  void UplinkPending(const StepContext& ctx) {
    for (size_t i = first_open_; i < contacts_.size(); ++i) {
      Contact& c = contacts_[i];
      if (c.state != Contact::kUp || ctx.t_ns >= c.end_ns) continue;
      Served& s = *Find(c.spacecraft_id);
      while (!s.pending.empty()) {
        msg::Telecommand tc = s.pending.front();
        s.pending.pop_front();
        if (tc.exec_time_ns() < ctx.t_ns + uplink_margin_ns_) {   // too late: its time (nearly) passed before a contact
          ++s.expired;
          spdlog::warn("ground: telecommand #{} ({}) for {} expired unsent: its time t = {:.0f} s came before a contact (less than the uplink margin ahead)",
                       tc.sequence_number(), link::TcName(static_cast<int32_t>(tc.command())), Label(s), tc.exec_time_ns() * 1e-9);
          LogUplink(ctx, s, 0, tc, "expired");
          if (s.operators.erase(tc.sequence_number())) {
            PublishUplinkStatus(ctx, s, tc.sequence_number(), msg::UPLINK_EXPIRED,
                                "its execution time came less than uplink_margin_s ahead before a contact");
          }
          continue;
        }
        Transmit(s, tc);
        ++s.sent;
        ++c.uplinked;
        LogUplink(ctx, s, c.id, tc, "sent");
        if (s.operators.erase(tc.sequence_number())) PublishUplinkStatus(ctx, s, tc.sequence_number(), msg::UPLINK_SENT, "");
      }
    }
  }

  void LogUplink(const StepContext& ctx, const Served& s, uint32_t contact, const msg::Telecommand& tc, const char* status) {
    if (!uplinks_csv_.is_open()) return;
    uplinks_csv_.Printf("%.3f,%s,%u,%u,%s,%.3f,%s\n", ctx.t(), s.name.empty() ? std::to_string(s.id).c_str() : s.name.c_str(),
                        contact, tc.sequence_number(), link::TcName(static_cast<int32_t>(tc.command())),
                        tc.exec_time_ns() * 1e-9, status);
  }

  // Sends now (no site), or queues for the spacecraft's next contact. (`sent` counts the planner's own.)
  void Send(Served& s, msg::Telecommand tc, bool count_sent) {
    tc.spacecraft_id(s.id);
    if (!has_site_) {
      Transmit(s, tc);
      if (count_sent) ++s.sent;
      return;
    }
    s.pending.push_back(tc);
  }

  // A telecommand on its way: on satsim/tc, or into this step's TC(11,4) for the link.
  void Transmit(Served& s, const msg::Telecommand& tc) {
    if (!via_link_) {
      tc_out_->Write(tc);
      return;
    }
    link::TcFrame f;
    f.sequence_number = tc.sequence_number();
    f.command = static_cast<int32_t>(tc.command());
    f.exec_time_ns = tc.exec_time_ns();
    f.args.assign(tc.args().begin(), tc.args().end());
    s.batch.push_back(std::move(f));
  }

  // This step's telecommands of s as TC(11,4) (each a time-tagged activity released at its execution time,
  // acceptance, start and completion reported), sent to the link.
  void FlushLink(const StepContext& ctx, Served& s) {
    if (s.batch.empty()) return;
    auto tai_of = [&](int64_t t_ns) { return link::TaiSecondsOf(epoch_.UnixTimeNs(t_ns), s.link.leap_seconds); };
    const auto uplinks = link::EncodeActivityUplinks(s.batch, s.link.apid, kLinkSourceId, &s.pus_count, tai_of,
                                                     link::kAckAcceptance | link::kAckStart | link::kAckCompletion);
    for (const link::ActivityUplink& u : uplinks) {
      if (!s.udp->Send(u.packet)) {
        ++s.link_send_failures;
        spdlog::error("ground: {}t = {:.0f} s: TC(11,4) of {} activities not sent: nothing listens on ccsds_link '{}''s 127.0.0.1:{}",
                      Prefix(s), ctx.t(), u.frames.size(), s.link.node, s.link.tc_port);
        continue;
      }
      ++s.link_packets;
      s.insertions[u.request_id] = u.activity_requests;
      for (size_t k = 0; k < u.frames.size(); ++k) {
        const link::TcFrame& f = s.batch[u.frames[k]];
        char what[96];
        std::snprintf(what, sizeof what, "%s for t = %.1f s", link::TcName(f.command), f.exec_time_ns * 1e-9);
        s.activities[u.activity_requests[k]] = what;
      }
      spdlog::info("ground: {}t = {:.0f} s: TC(11,4) 0x{:08x} of {} activities to ccsds_link '{}'", Prefix(s), ctx.t(), u.request_id,
                   u.frames.size(), s.link.node);
    }
    s.batch.clear();
  }

  // The link's answers: its request verification reports are the station's ACKs (as OnAck counts them).
  void PollLink(Served& s) {
    std::vector<uint8_t> d;
    while (s.udp->Receive(d)) {
      const link::TmCheck c = link::CheckTm(d.data(), d.size());
      if (!c.ok || c.packet.apid != s.link.apid) continue;
      ++s.link_tm;
      const link::TmPacket& p = c.packet;
      if (p.service != link::kServiceVerification || p.source_data.size() < 4 || p.destination_id != kLinkSourceId) continue;
      const uint32_t id = link::RequestIdOf(p.source_data.data());
      const bool failed = p.subtype % 2 == 0;
      if (auto in = s.insertions.find(id); in != s.insertions.end()) {
        if (failed) {   // none of its activities was inserted
          s.nacked += in->second.size();
          spdlog::warn("ground: {}TC(11,4) 0x{:08x} of {} activities refused: {}", Prefix(s), id, in->second.size(), link::DescribeTm(p));
          for (uint32_t a : in->second) s.activities.erase(a);
        }
        if (failed || p.subtype == 7) s.insertions.erase(in);
        continue;
      }
      auto a = s.activities.find(id);
      if (a == s.activities.end()) continue;
      switch (p.subtype) {
        case 1: ++s.acked; break;
        case 2:
          ++s.nacked;
          spdlog::warn("ground: {}NACK for {}: {}", Prefix(s), a->second, link::DescribeTm(p));
          s.activities.erase(a);
          break;
        case 7:
          ++s.executed;
          s.activities.erase(a);
          break;
        case 4:
        case 8:
          ++s.execution_failures;
          spdlog::warn("ground: {}{} accepted but not executed: {}", Prefix(s), a->second, link::DescribeTm(p));
          s.activities.erase(a);
          break;
        default: break;
      }
    }
  }

  // ---------------------------------------------------------------- planning and its bookkeeping
  // Propagates `prop` to t, executing on the way the committed burns of s it meets (a part when t falls in
  // one): what the ground predicts from a downlinked orbit older than the burns it commanded since.
  static void AdvanceWithBurns(astro::OrbitPropagator& prop, const Served& s, double t) {
    for (const auto& b : s.committed) {
      const double from = std::max(b.t_start, prop.time()), to = std::min(b.t_start + b.duration, t);
      if (to <= from) continue;
      ground::PlannedBurn part = b;
      part.t_start = from;
      part.duration = to - from;
      ground::ExecuteBurn(prop, part, s.setup.config.thrust, s.setup.config.isp);
    }
    if (t > prop.time()) prop.PropagateTo(t);
  }

  void OnAck(Served& s, const msg::TelecommandAck& a) {
    if (a.executed()) {
      ++s.executed;
      return;
    }
    if (a.accepted() && a.reason().size() > 0) {   // accepted, then not executable at its time
      ++s.execution_failures;
      spdlog::warn("ground: {}telecommand #{} accepted but not executed: {}", Prefix(s), a.sequence_number(), a.reason().to_string());
      return;
    }
    if (a.accepted()) {
      ++s.acked;
    } else {
      ++s.nacked;
      spdlog::warn("ground: {}NACK for telecommand #{}: {}", Prefix(s), a.sequence_number(), a.reason().to_string());
    }
  }

  void OnTelemetry(Served& s, const msg::FswTelemetry& t) {
    std::map<std::string, double> v;
    for (const auto& p : t.points()) v[p.name().to_string()] = p.value();
    const char* need[] = {"p_NB_N[0]", "p_NB_N[1]", "p_NB_N[2]", "v_NB_N[0]", "v_NB_N[1]", "v_NB_N[2]", "fix_valid"};
    for (const char* n : need) {
      if (!v.count(n)) return;   // a telemetry frame without the orbit: nothing to plan from
    }
    if (v["fix_valid"] == 0) return;
    s.orbit.p_NB_N = {v["p_NB_N[0]"], v["p_NB_N[1]"], v["p_NB_N[2]"]};
    s.orbit.v_NB_N = {v["v_NB_N[0]"], v["v_NB_N[1]"], v["v_NB_N[2]"]};
    // Mass: the start mass less the propellant used (the thruster's tank as the FSW reports it).
    s.orbit.mass = s.setup.mass - (v.count("propellant_mass") ? s.setup.propellant - v["propellant_mass"] : 0.0);
    s.orbit_t_ns = t.header().sim_time_ns();
    s.have_orbit = true;
  }

  // An operator's telecommand (satsim/ground/uplink, or .../immediate for immediate delivery): relayed to its
  // spacecraft at once when the link is up, else queued for its next acquired contact — or, asked immediate,
  // refused then (not kept). Each decision is answered on satsim/ground/uplink/status.
  void Relay(const StepContext& ctx, const msg::Telecommand& in, bool immediate) {
    Served* s = has_site_ ? Find(in.spacecraft_id()) : &served_.front();
    if (!s) {
      spdlog::warn("ground: operator telecommand #{} from '{}' is for spacecraft {}, which this station does not serve: dropped",
                   in.sequence_number(), in.header().source_node().to_string(), in.spacecraft_id());
      ++unknown_relays_;
      return;
    }
    const bool up = !has_site_ || LinkUp(s->id, ctx.t_ns);
    if (immediate && !up) {
      const int64_t next = NextContactStart(s->id);
      char why[160];
      if (next >= 0) {
        std::snprintf(why, sizeof why, "spacecraft %s is not in contact at t = %.1f s (its next contact starts at t = %.1f s)",
                      Label(*s).c_str(), ctx.t(), next * 1e-9);
      } else {
        std::snprintf(why, sizeof why, "spacecraft %s is not in contact at t = %.1f s (no contact of it scheduled yet)", Label(*s).c_str(),
                      ctx.t());
      }
      spdlog::warn("ground: operator telecommand #{} ({}) for immediate delivery refused: {}", in.sequence_number(),
                   link::TcName(static_cast<int32_t>(in.command())), why);
      ++s->refused_immediate;
      LogUplink(ctx, *s, 0, in, "refused");
      PublishUplinkStatus(ctx, *s, in.sequence_number(), msg::UPLINK_REFUSED, why);
      return;
    }
    spdlog::info("ground: relaying operator telecommand #{} ({}) from '{}' for {}t = {:.1f} s{}", in.sequence_number(),
                 link::TcName(static_cast<int32_t>(in.command())), in.header().source_node().to_string(), Prefix(*s),
                 in.exec_time_ns() * 1e-9, up ? "" : " (at its next contact)");
    s->operators.insert(in.sequence_number());
    Send(*s, in, false);
    if (!has_site_) PublishUplinkStatus(ctx, *s, in.sequence_number(), msg::UPLINK_SENT, "");
    else if (!up) PublishUplinkStatus(ctx, *s, in.sequence_number(), msg::UPLINK_QUEUED, "");
    // (In contact: UplinkPending sends it at this step and says SENT.)
    ++s->relayed;
    // The planner's numbering continues above what was relayed (the FSW refuses a number not above the last).
    // (In 64 bits: a relayed 4294967295 must not wrap the planner's numbering to 0.)
    const uint64_t after = static_cast<uint64_t>(in.sequence_number()) + 1;
    s->next_sequence = static_cast<uint32_t>(std::min<uint64_t>(std::max<uint64_t>(s->next_sequence, after), UINT32_MAX));
  }

  // Whether spacecraft `id`'s link is up now: an acquired contact of it, not ended.
  bool LinkUp(uint16_t id, int64_t t_ns) const {
    for (size_t i = first_open_; i < contacts_.size(); ++i) {
      const Contact& c = contacts_[i];
      if (c.spacecraft_id == id && c.state == Contact::kUp && t_ns < c.end_ns) return true;
    }
    return false;
  }

  // The start of spacecraft `id`'s next scheduled contact, or -1.
  int64_t NextContactStart(uint16_t id) const {
    for (size_t i = first_open_; i < contacts_.size(); ++i) {
      const Contact& c = contacts_[i];
      if (c.spacecraft_id == id && c.state == Contact::kScheduled) return c.start_ns;
    }
    return -1;
  }

  void PublishUplinkStatus(const StepContext& ctx, const Served& s, uint32_t sequence, msg::UplinkDisposition d,
                           const std::string& reason) {
    msg::UplinkStatus u;
    u.spacecraft_id(s.id);
    u.header().sim_time_ns(ctx.t_ns);
    u.header().step(ctx.step);
    u.header().source_node(name());
    u.sequence_number(sequence);
    u.disposition(d);
    u.next_contact_ns(d == msg::UPLINK_QUEUED || d == msg::UPLINK_REFUSED ? NextContactStart(s.id) : -1);
    u.reason(reason.substr(0, 255));
    uplink_status_out_->Write(u);
  }

  void Plan(const StepContext& ctx, Served& sv) {
    // The next cycle: one cycle on, or after this one's last committed burn (ground::NextPlanningTime).
    const int64_t cycle_end_ns = std::min(ctx.t_ns + cycle_ns_, duration_ns_);
    sv.next_plan_ns = ctx.t_ns + cycle_ns_;
    if (!sv.have_orbit) {
      // A place plans as soon as it hears the spacecraft's first orbit; otherwise the next cycle tries again.
      spdlog::warn("ground: {}no orbit telemetry yet at t = {:.0f} s: cycle not planned{}", Prefix(sv), ctx.t(),
                   has_site_ ? " (it will be at the first telemetry heard)" : "");
      if (has_site_) sv.next_plan_ns = INT64_MAX;
      return;
    }
    astro::OrbitState s = sv.orbit;
    if (sv.orbit_t_ns != ctx.t_ns) {
      // The latest downlinked orbit is older than now: predicted to now, with the burns committed since.
      astro::OrbitPropagator prop(sv.setup.config.forces, epoch_, s, {}, sv.orbit_t_ns * 1e-9, false);
      AdvanceWithBurns(prop, sv, ctx.t());
      s = prop.state();
    }
    const double t0 = ctx.t(), t1 = cycle_end_ns * 1e-9;
    const auto all = ground::PlanCorrections(epoch_, s, t0, sv.setup.config, sv.ref.rate, sv.ref.raan_ref, sv.ref.t_ref,
                                             planner_ == "naive");
    const std::vector<ground::PlannedBurn> burns =
        ground::BurnsOfCycle(all, t0, t1, sv.setup.config.lead_time, cycle_end_ns >= duration_ns_);
    sv.next_plan_ns = std::max(sv.next_plan_ns, Ns(ground::NextPlanningTime(burns, t1)));
    ++sv.plans;
    const auto frames = ground::BurnsToTelecommands(burns, sv.next_sequence, sv.setup.settle);
    msg::CorrectionPlan plan;
    plan.spacecraft_id(sv.id);
    plan.plan_id(static_cast<uint32_t>(sv.plans));
    const ground::BurnsCost cost = ground::CostOfBurns(burns, sv.setup.config.thrust, sv.setup.config.isp, s.mass);
    for (const auto& b : burns) {
      spdlog::info("ground: {}plan {}: burn at t = {:.0f} s ({:.2f} days), {:.0f} s, dv {:+.3f} m/s, attitude {}, rule '{}'",
                   Prefix(sv), sv.plans, b.t_start, b.t_start / 86400, b.duration, b.dv, b.attitude, b.rule);
    }
    for (const auto& f : frames) {
      msg::Telecommand tc;
      tc.sequence_number(f.sequence_number);
      tc.command(static_cast<msg::TelecommandId>(f.command));
      tc.exec_time_ns(f.exec_time_ns);
      for (double a : f.args) tc.args().push_back(a);
      tc.crc32(f.crc32);
      Send(sv, tc, true);
      msg::PlannedCommand pc;
      pc.command(tc.command());
      pc.exec_time_ns(f.exec_time_ns);
      pc.args(tc.args());
      plan.commands().push_back(pc);
      sv.next_sequence = f.sequence_number + 1;
    }
    sv.committed.insert(sv.committed.end(), burns.begin(), burns.end());
    plan.total_dv(cost.total_dv);
    plan.propellant_mass(cost.propellant);
    plan_out_->Write(plan);
    sv.planned_burns += burns.size();
    sv.planned_dv += cost.total_dv;
    spdlog::info("ground: {}plan {} at t = {:.0f} s: {} burns, {:.3f} m/s, {:.3f} kg, {} telecommands {}", Prefix(sv), sv.plans, t0,
                 burns.size(), cost.total_dv, cost.propellant, frames.size(), has_site_ ? "queued for contacts" : "uplinked");
  }

  static constexpr uint16_t kLinkSourceId = 1;   // the station's source ID on the link (satsim-ground uplink's too)
  astro::Epoch epoch_;
  int64_t duration_ns_;
  bool via_link_ = false;
  std::vector<Served> served_;
  std::string planner_;
  int64_t cycle_ns_ = 0, contact_ns_ = 0, operator_poll_ns_ = 0;
  // The place (with a site).
  bool has_site_ = false;
  ground::GroundSite site_;
  ground::ScheduleRule rule_;
  int64_t horizon_ns_ = 0, next_schedule_ns_ = 0, antenna_free_ = INT64_MIN;
  double sample_s_ = 60;
  int64_t uplink_margin_ns_ = 0;
  double guard_s_ = 60;
  std::vector<Contact> contacts_;
  size_t first_open_ = 0;
  uint64_t windows_ = 0, unknown_relays_ = 0;
  OutputFile visibility_csv_, contacts_csv_, uplinks_csv_;
  Input<msg::FswTelemetry>* telemetry_;
  Input<msg::TelecommandAck>* acks_;
  Input<msg::Telecommand>* uplink_;
  Input<msg::Telecommand>* uplink_immediate_;
  Output<msg::UplinkStatus>* uplink_status_out_;
  Input<msg::PlantTruth>* truth_;
  Output<msg::Telecommand>* tc_out_;
  Output<msg::CorrectionPlan>* plan_out_;
  Output<msg::GroundContact>* contact_out_;
};

}  // namespace

const runtime::PortTable& GroundStationPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::FswTelemetry>("telemetry", topics::kFswTelemetry),
      runtime::InPort<msg::TelecommandAck>("acks", topics::kTelecommandAck, QosKind::kCommand),
      runtime::InPort<msg::Telecommand>("uplink", topics::kGroundUplink, QosKind::kCommand),
      runtime::InPort<msg::Telecommand>("uplink_immediate", topics::kGroundUplinkImmediate, QosKind::kCommand),
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
      runtime::OutPort<msg::Telecommand>("tc", topics::kTelecommand, QosKind::kCommand),
      runtime::OutPort<msg::CorrectionPlan>("plan", topics::kCorrectionPlan, QosKind::kState),
      runtime::OutPort<msg::GroundContact>("contact", topics::kGroundContact),
      runtime::OutPort<msg::UplinkStatus>("uplink_status", topics::kGroundUplinkStatus, QosKind::kCommand),
  };
  return table;
}

std::unique_ptr<Node> MakeGroundStationNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<GroundStationNode>(spec, scenario);
}

}  // namespace satsim::nodes
