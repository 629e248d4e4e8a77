// Truth-side check of one antenna's service (docs/ground.md, "The ground station as a place"): from the
// plant's truth of every spacecraft and what went over the air — the telecommands on satsim/tc and the
// station's contact events — never from the station's own counters:
//   antenna_conflicts: the times two spacecraft were served at once — a telecommand sent to one spacecraft
//     while another's contact was up, or a contact acquired while another's was still up;
//   uplinks_out_of_view: telecommands sent while their spacecraft was below the site's mask in truth;
//   contact_geometry_errors: contacts the station reported acquired (or missed) against what the truth's
//     elevation at that time says;
//   contacts_checked, contact_time_s: the acquired contacts and their link time.
// The site is the fleet's ground station's (its `site:`).
#include <spdlog/spdlog.h>

#include <map>

#include "maintenance_nodes.h"
#include "satsim/astro/constants.h"
#include "satsim/ground/site.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/topics.h"

namespace satsim::nodes {

using namespace satsim::runtime;

namespace {

class ContactEvaluatorNode final : public Node {
 public:
  ContactEvaluatorNode(const NodeSpec& spec, const Scenario& sc)
      : Node(spec.name, spec.spacecraft_id), epoch_(astro::Epoch::FromIsoUtc(sc.epoch_utc)) {
    ConfigReader r = NodeConfig(spec, sc);
    r.Finish();
    // The ground station's site: its node, or (`satsim plot`, where a replay stands in for it) its entry in
    // the scenario file's shared `nodes:`.
    NodeSpec station;
    for (const NodeSpec& n : sc.nodes) {
      if (n.kind == "ground_station") station = n;
    }
    const YAML::Node listed = sc.root ? sc.root["nodes"] : YAML::Node();
    if (station.kind.empty() && listed && listed.IsSequence()) {
      for (const YAML::Node& n : listed) {
        if (!n.IsMap() || !n["kind"] || n["kind"].as<std::string>() != "ground_station") continue;
        station.kind = "ground_station";
        station.name = n["name"] ? n["name"].as<std::string>() : "";
        station.path = "nodes." + station.name;
        station.config = n;
      }
    }
    if (station.kind.empty() || !station.config["site"]) {
      r.Fail("kind", "= contact_evaluator needs a ground_station node with a `site` in the scenario");
    }
    site_ = ReadGroundSite(NodeConfig(station, sc).Child("site"));   // (checked whole by the station)
    RunEveryStep();
    truth_ = &DeclareInput<msg::PlantTruth>(ContactEvaluatorPorts(), "truth");
    tc_ = &DeclareInput<msg::Telecommand>(ContactEvaluatorPorts(), "tc");
    contact_ = &DeclareInput<msg::GroundContact>(ContactEvaluatorPorts(), "contact");
  }

  int64_t Step(const StepContext& ctx) override {
    for (const auto& t : truth_->samples()) {
      Truth& x = truth_of_[t.spacecraft_id()];
      x.t_ns = t.header().sim_time_ns();
      x.p_NB_N = {t.p_NB_N()[0], t.p_NB_N()[1], t.p_NB_N()[2]};
      x.valid = true;
    }
    for (const auto& c : contact_->samples()) OnContact(c);
    for (const auto& tc : tc_->samples()) {
      ++uplinks_;
      const uint16_t k = tc.spacecraft_id();
      for (const auto& [id, up] : up_) {
        if (id != k && up) {
          ++antenna_conflicts_;
          spdlog::error("contact evaluator: t = {:.0f} s: telecommand #{} sent to spacecraft {} while spacecraft {}'s contact is up",
                        ctx.t(), tc.sequence_number(), k, id);
        }
      }
      if (!InView(k, tc.header().sim_time_ns())) {
        ++uplinks_out_of_view_;
        spdlog::error("contact evaluator: t = {:.0f} s: telecommand #{} sent to spacecraft {} below the mask in truth", ctx.t(),
                      tc.sequence_number(), k);
      }
    }
    return INT64_MAX;
  }

  void Finalize(nlohmann::json& m) override {
    m["antenna_conflicts"] = antenna_conflicts_;
    m["uplinks_out_of_view"] = uplinks_out_of_view_;
    m["contact_geometry_errors"] = geometry_errors_;
    m["contacts_checked"] = acquired_;
    m["contact_time_s"] = contact_time_;
    m["uplinks_checked"] = uplinks_;
    m["contact_truth_missing"] = no_truth_;   // checks without a truth sample of that time (each counted as an error)
  }

 private:
  struct Truth {
    bool valid = false;
    int64_t t_ns = 0;
    astro::Vec3 p_NB_N = astro::Vec3::Zero();
  };

  // Whether spacecraft k is at or above the mask in truth at t_ns (its truth sample of that time).
  bool InView(uint16_t k, int64_t t_ns) {
    auto it = truth_of_.find(k);
    if (it == truth_of_.end() || !it->second.valid || it->second.t_ns != t_ns) {
      ++no_truth_;
      return false;
    }
    return ground::LookAnglesOf(site_, epoch_.Gmst(t_ns), it->second.p_NB_N).elevation >=
           site_.elevation_mask_deg * constants::kDeg;
  }

  void OnContact(const msg::GroundContact& c) {
    const uint16_t k = c.spacecraft_id();
    const int64_t t = c.header().sim_time_ns();
    switch (c.event()) {
      case msg::CONTACT_ACQUIRED:
        for (const auto& [id, up] : up_) {
          if (id != k && up) {
            ++antenna_conflicts_;
            spdlog::error("contact evaluator: t = {:.0f} s: contact {} with spacecraft {} acquired while spacecraft {}'s is up",
                          t * 1e-9, c.contact_id(), k, id);
          }
        }
        if (!InView(k, t)) {
          ++geometry_errors_;
          spdlog::error("contact evaluator: contact {} with spacecraft {} acquired at t = {:.0f} s below the mask in truth",
                        c.contact_id(), k, t * 1e-9);
        }
        up_[k] = true;
        up_since_[k] = t;
        ++acquired_;
        break;
      case msg::CONTACT_MISSED:
        if (InView(k, t)) {
          ++geometry_errors_;
          spdlog::error("contact evaluator: contact {} with spacecraft {} missed at t = {:.0f} s though above the mask in truth",
                        c.contact_id(), k, t * 1e-9);
        }
        break;
      case msg::CONTACT_LOST:
      case msg::CONTACT_ENDED:
        if (up_[k]) contact_time_ += (t - up_since_[k]) * 1e-9;
        up_[k] = false;
        break;
      default:
        break;
    }
  }

  astro::Epoch epoch_;
  ground::GroundSite site_;
  std::map<uint16_t, Truth> truth_of_;
  std::map<uint16_t, bool> up_;
  std::map<uint16_t, int64_t> up_since_;
  uint64_t antenna_conflicts_ = 0, uplinks_out_of_view_ = 0, geometry_errors_ = 0, acquired_ = 0, uplinks_ = 0,
           no_truth_ = 0;
  double contact_time_ = 0;
  Input<msg::PlantTruth>* truth_;
  Input<msg::Telecommand>* tc_;
  Input<msg::GroundContact>* contact_;
};

}  // namespace

const runtime::PortTable& ContactEvaluatorPorts() {
  static const runtime::PortTable table = {
      runtime::InPort<msg::PlantTruth>("truth", topics::kPlantTruth),
      runtime::InPort<msg::Telecommand>("tc", topics::kTelecommand, QosKind::kCommand),
      runtime::InPort<msg::GroundContact>("contact", topics::kGroundContact),
  };
  return table;
}

std::unique_ptr<Node> MakeContactEvaluatorNode(const NodeSpec& spec, const Scenario& scenario) {
  return std::make_unique<ContactEvaluatorNode>(spec, scenario);
}

}  // namespace satsim::nodes
