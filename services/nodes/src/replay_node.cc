// Node kind `replay`: a recording (docs/recording.md) standing in for some of the nodes of the run that
// made it. In every step it writes what those nodes wrote at that sim time, in recorded order, on the
// same topics, stamped as its own; the nodes that consume them run live (in-process or over DDS). A
// scenario without a plant starts with a replay node, which then owns time.
//
//   - name: replay
//     kind: replay
//     file: /work/out/tumble/record.db   # absolute, or relative to the scenario file and inside its folder
//     nodes: [plant, magnetometer]      # the recorded nodes it stands in for (default: every node)
//     topics: [satsim/plant/truth]      # optionally only these of their topics
//     from_s: 0                         # optionally only this sim-time range
//     to_s: 600
#include "replay_node.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "recording.h"
#include "satsim/nodes/registry.h"

namespace satsim::nodes {

using namespace satsim::runtime;

namespace {

class ReplayNode final : public Node {
 public:
  ReplayNode(const NodeSpec& spec, const Scenario& sc) : Node(spec.name, spec.spacecraft_id) {
    ConfigReader r = NodeConfig(spec, sc);
    const std::string file = r.String("file");
    try {
      path_ = runtime::ScenarioRelativePath(sc.file, file, "file");
    } catch (const runtime::ScenarioError& e) {
      r.Fail("file", e.what());
    }
    const auto nodes = r.Strings("nodes");
    const auto topics = r.Strings("topics");
    if (r.Has("from_s")) from_ns_ = static_cast<int64_t>(std::llround(r.Number("from_s", -1e9, 1e9) * 1e9));
    if (r.Has("to_s")) to_ns_ = static_cast<int64_t>(std::llround(r.Number("to_s", -1e9, 1e9) * 1e9));
    r.Finish();
    try {
      const recorder::RecordingReader rec(path_);
      const auto sources = rec.Sources();
      std::set<std::string> seen_nodes, seen_topics;
      for (const auto& t : rec.Topics()) {
        seen_topics.insert(t.name);
        auto src = sources.find(t.id);
        if (src != sources.end()) seen_nodes.insert(src->second.begin(), src->second.end());
        if (t.qos == "clock") continue;   // the step protocol belongs to the live run
        if (!topics.empty() && std::find(topics.begin(), topics.end(), t.name) == topics.end()) continue;
        bool wanted = nodes.empty();
        if (src != sources.end()) {
          for (const auto& n : nodes) wanted = wanted || src->second.count(n);
        }
        if (!wanted) continue;
        if (!IsQosKindName(t.qos)) {
          r.Fail("file", "records topic " + t.name + " with QoS kind '" + t.qos.substr(0, 32) +
                             "', which is not clock, command, state or data");
        }
        const TypeOps* ops = FindTypeOps(t.type_name);
        if (!ops) r.Fail("file", "records topic " + t.name + " of type " + t.type_name + ", unknown to this build");
        Stream s;
        s.out = &DeclareAnyOutput(t.name, t.name, *ops, QosKindFromName(t.qos));
        streams_[t.id] = std::move(s);
      }
      for (const auto& n : nodes) {
        if (!seen_nodes.count(n)) r.Fail("nodes", "names '" + n + "', which wrote nothing in " + path_);
      }
      for (const auto& t : topics) {
        if (!seen_topics.count(t)) r.Fail("topics", "names '" + t + "', which is not in " + path_);
      }
      nodes_.insert(nodes.begin(), nodes.end());
    } catch (const recorder::RecordingError& e) {
      r.Fail("file", std::string("cannot be replayed: ") + e.what());
    }
    if (streams_.empty()) r.Fail("nodes", "select no recorded topic in " + path_);
  }

  void Initialize(const InitContext&) override {
    const recorder::RecordingReader rec(path_);
    rec.ForEach(0, from_ns_, to_ns_, [&](const recorder::MessageRow& m) {
      if (!streams_.count(m.topic_id)) return;
      if (!nodes_.empty() && !nodes_.count(m.source_node)) return;
      messages_.push_back({m.topic_id, m.sim_time_ns, m.payload});
    });
    spdlog::info("replay: {} messages on {} topics from {}", messages_.size(), streams_.size(), path_);
  }

  int64_t Step(const StepContext& ctx) override {
    while (next_ < messages_.size() && messages_[next_].t_ns <= ctx.t_ns) {
      const Message& m = messages_[next_++];
      Stream& s = streams_.at(m.topic_id);
      void* sample = s.out->ops().create();
      const bool ok = s.out->ops().from_cdr(m.payload.data(), m.payload.size(), sample);
      if (ok) s.out->Write(sample);
      s.out->ops().destroy(sample);
      if (!ok) {
        throw std::runtime_error("replay: a recorded sample of " + s.out->topic() + " at " + std::to_string(m.t_ns) +
                                 " ns does not deserialize");
      }
      ++replayed_;
    }
    return next_ < messages_.size() ? messages_[next_].t_ns : kNever;
  }

  void Finalize(nlohmann::json& metrics) override { metrics["replayed_messages"] = replayed_; }

 private:
  struct Stream {
    AnyOutput* out = nullptr;
  };
  struct Message {
    int64_t topic_id, t_ns;
    std::vector<uint8_t> payload;
  };
  std::string path_;
  std::set<std::string> nodes_;
  int64_t from_ns_ = INT64_MIN, to_ns_ = INT64_MAX;
  std::map<int64_t, Stream> streams_;
  std::vector<Message> messages_;
  size_t next_ = 0;
  uint64_t replayed_ = 0;
};

}  // namespace

std::unique_ptr<runtime::Node> MakeReplayNode(const runtime::NodeSpec& spec, const runtime::Scenario& scenario) {
  return std::make_unique<ReplayNode>(spec, scenario);
}

}  // namespace satsim::nodes
