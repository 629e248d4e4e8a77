// satsim-console: the live console of a run, or of a recording (docs/console.md).
//   satsim-console --scenario S.yaml [--run-id ID] [--taps] [--port 8765] [--identity DIR]   a running run
//   satsim-console --recording DIR/record.db [--port 8765] [--speed X]                        a finished one
// One loopback port serves the Foxglove WebSocket protocol (any Foxglove client) and the console's own page
// (http://127.0.0.1:PORT/). Live, it is a best-effort reader of the run (the node processes' recording taps
// in lockstep runs, every topic otherwise): the run never waits for it, and what it misses is counted. From a
// recording it plays the messages back in sim-time order at a chosen speed, and seeks.
#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "recording.h"
#include "satsim/astro/epoch.h"
#include "satsim/console/figures.h"
#include "satsim/console/hub.h"
#include "satsim/console/web_server.h"
#include "satsim/ground/plan_file.h"
#include "satsim/link/telecommand_frame.h"
#include "satsim/nodes/registry.h"
#include "satsim/runtime/dds_bus.h"
#include "satsim/runtime/log.h"
#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/raw_sample.h"
#include "satsim/runtime/topics.h"
#include "satsim_idl_text.h"
#include "satsim_web_files.h"
#include "satsimPubSubTypes.h"

using namespace satsim;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

std::atomic<bool> g_stop{false};
void OnSignal(int) { g_stop = true; }

// The topics whose every sample the page gets (rare: commands and their answers, failures, plans, events).
std::set<std::string> EventTopics() {
  return {topics::kTelecommand,         topics::kTelecommandAck,      topics::kGroundUplink,
          topics::kGroundUplinkImmediate, topics::kGroundUplinkStatus, topics::kDeviceFailure,
          topics::kDeviceFailureStatus, topics::kCorrectionPlan,      topics::kOrbitEvent,
          topics::kGroundContact};
}

std::map<std::string, console::WebFile> PageFiles() {
  std::map<std::string, console::WebFile> files;
  for (const auto& f : kWebFiles) files[f.path] = {f.type, f.body};
  std::ifstream in(SATSIM_CHARTJS, std::ios::binary);
  std::string chart((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in.good() && !in.eof()) chart.clear();
  if (chart.empty()) {
    throw std::runtime_error(std::string("cannot read ") + SATSIM_CHARTJS +
                             " (Debian's libjs-chart.js; scripts/setup.sh installs it): the page's plots need it");
  }
  files["/chart.min.js"] = {"text/javascript; charset=utf-8", chart};
  return files;
}

json SpacecraftList(const json& fleet, uint16_t single_id) {
  json list = json::array();
  if (fleet.is_object() && !fleet.empty()) {
    for (auto it = fleet.begin(); it != fleet.end(); ++it) list.push_back({{"name", it.key()}, {"id", it.value()}});
  } else {
    list.push_back({{"name", "spacecraft"}, {"id", single_id}});
  }
  return list;
}

json FiguresJson(const std::vector<std::string>& topic_names) {
  json f = json::array();
  for (const auto& d : console::DefaultFigures(topic_names)) f.push_back({{"topic", d.topic}, {"column", d.column}, {"label", d.label}});
  return f;
}

// The telecommands the page's uplink form offers: the IDL's TelecommandId, by value.
json TelecommandNames(const recorder::IdlSchema& schema) {
  json list = json::array();
  if (const auto* v = schema.EnumValues("TelecommandId")) {
    for (size_t i = 0; i < v->size(); ++i) list.push_back({{"id", i}, {"name", (*v)[i]}});
  }
  return list;
}

// The figures of every spacecraft from its newest truth and environment, then the pages' flush.
void FlushWithFigures(console::Hub& hub) {
  for (uint16_t sc : hub.SpacecraftSeen(topics::kPlantTruth)) {
    console::Values truth, env;
    const bool have_truth = hub.LatestValues(topics::kPlantTruth, sc, &truth);
    const bool have_env = hub.LatestValues(topics::kEnvironment, sc, &env);
    if (!have_truth) continue;
    const console::Values fig = console::DeriveFigures(&truth, have_env ? &env : nullptr);
    const auto t = truth.find("header.sim_time_ns");
    hub.PublishDerived(console::kFiguresTopic, sc, t == truth.end() ? 0 : static_cast<int64_t>(t->second), fig);
  }
  hub.FlushPages();
}

// ------------------------------------------------------------------------------------------ live sources
// A sample of one topic, raw: straight to its channel.
class TopicSink final : public runtime::SampleSink {
 public:
  TopicSink(console::Hub* hub, uint32_t channel, bool clock) : hub_(hub), channel_(channel), clock_(clock) {}
  void OnSample(const void* sample) override {
    const auto& raw = *static_cast<const runtime::RawSample*>(sample);
    const runtime::RawHeaderView h = runtime::ReadRawHeader(raw.cdr.data(), raw.cdr.size());
    hub_->Publish(channel_, h.sim_time_ns, raw.cdr.data(), raw.cdr.size());
    if (clock_) {
      hub_->SetTime(h.sim_time_ns, h.step);
      started = true;
    }
  }
  std::atomic<bool> started{false};

 private:
  console::Hub* hub_;
  uint32_t channel_;
  bool clock_;
};

// A process's recording tap: every sample of its batches to the channel of its topic.
class TapSink final : public runtime::SampleSink {
 public:
  explicit TapSink(console::Hub* hub) : hub_(hub) {}
  void OnSample(const void* sample) override {
    const auto& b = *static_cast<const msg::TapBatch*>(sample);
    const std::string process = b.header().source_node().to_string();
    std::lock_guard<std::mutex> lock(mutex_);
    uint64_t& seen = seen_[process];
    if (b.first_sample() > seen) lost_ += b.first_sample() - seen;   // (best effort: a batch that did not come)
    seen = b.first_sample() + b.samples().size();
    std::vector<uint32_t>& ids = ids_[process];
    for (size_t i = ids.size(); i < b.topics().size(); ++i) {
      const auto& t = b.topics()[i];
      uint32_t id = 0;
      try {
        id = hub_->AddChannel(t.topic(), t.type_name());
      } catch (const std::exception& e) {
        spdlog::warn("tap of '{}': topic {} of type {} not shown: {}", process, t.topic(), t.type_name(), e.what());
      }
      ids.push_back(id);
    }
    for (const auto& s : b.samples()) {
      if (s.topic() >= ids.size() || ids[s.topic()] == 0) continue;
      const runtime::RawHeaderView h = runtime::ReadRawHeader(s.cdr().data(), s.cdr().size());
      hub_->Publish(ids[s.topic()], h.sim_time_ns, s.cdr().data(), s.cdr().size());
    }
  }
  uint64_t lost() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lost_;
  }

 private:
  console::Hub* hub_;
  std::mutex mutex_;
  std::map<std::string, uint64_t> seen_;
  std::map<std::string, std::vector<uint32_t>> ids_;
  uint64_t lost_ = 0;
};

// The page's uplink form: one telecommand, checked as a plan file is (ground/plan_file.h), then written on
// satsim/ground/uplink like `satsim-ground uplink` (the ground station forwards it; its ACK comes back on
// satsim/tc/ack and shows in the page's telecommand list).
class Uplinker {
 public:
  Uplinker(runtime::DdsBus& bus, const runtime::Scenario& sc) : sc_(sc) {
    try {
      // (Raw, like every reader of this participant: one participant registers a type name once, raw or typed.)
      writer_ = bus.CreateWriter(topics::kGroundUplink, runtime::MessageTraits<msg::Telecommand>::Ops().raw_ops(),
                                 runtime::QosKind::kCommand);
    } catch (const std::exception& e) {
      refusal_ = std::string("this console may not uplink: ") + e.what();
      spdlog::info("{} (the page's uplink form is off; docs/console.md)", refusal_);
    }
  }
  bool enabled() const { return writer_ != nullptr; }
  // The answer for the page: {"op":"uplink_result","ok":...,"message":...}.
  json Send(const json& request, int64_t now_ns, uint32_t last_sequence) {
    if (!writer_) return {{"op", "uplink_result"}, {"ok", false}, {"message", refusal_}};
    try {
      if (!request.contains("command_id") || !request.contains("delay_s")) {
        throw ground::PlanError("uplink: the request needs command_id and delay_s");
      }
      const json& d = request["delay_s"];
      if (!d.is_number() || d.get<double>() < 0 || d.get<double>() > 1e9) {
        throw ground::PlanError("uplink: delay_s = " + d.dump() + ": must be a number of seconds in 0..1e9");
      }
      uint16_t sc_id = sc_.spacecraft_id;
      if (request.contains("spacecraft_id")) {
        const json& s = request["spacecraft_id"];
        if (!s.is_number_unsigned() || s.get<uint64_t>() < 1 || s.get<uint64_t>() > 65535) {
          throw ground::PlanError("uplink: spacecraft_id = " + s.dump() + ": must be an integer in 1..65535");
        }
        sc_id = static_cast<uint16_t>(s.get<uint64_t>());
      }
      // The telecommand as a plan file's entry: the same checks as `satsim-ground uplink` (types, ranges, CRC).
      link::TcFrame f;
      f.sequence_number = last_sequence + 1;
      if (!request["command_id"].is_number_integer()) {
        throw ground::PlanError("uplink: command_id = " + request["command_id"].dump() + ": must be an integer");
      }
      f.command = request["command_id"].get<int32_t>();
      f.exec_time_ns = now_ns + static_cast<int64_t>(d.get<double>() * 1e9);
      if (request.contains("args")) {
        if (!request["args"].is_array()) throw ground::PlanError("uplink: args must be an array of numbers");
        for (const auto& a : request["args"]) {
          if (!a.is_number()) throw ground::PlanError("uplink: args must be an array of numbers, got " + a.dump());
          f.args.push_back(a.get<double>());
        }
      }
      f.crc32 = link::TelecommandCrc32(f);
      json plan = {{"telecommands", json::array({{{"sequence_number", f.sequence_number}, {"command_id", f.command},
                                                   {"exec_time_ns", f.exec_time_ns}, {"args", f.args},
                                                   {"crc32", f.crc32}}})}};
      const ground::PlanFile checked = ground::ReadPlan(plan.dump(), "the console's uplink");
      const link::TcFrame& c = checked.telecommands.at(0);
      msg::Telecommand tc;
      tc.spacecraft_id(sc_id);
      tc.header().source_node("satsim-console");
      tc.header().sim_time_ns(now_ns);
      tc.sequence_number(c.sequence_number);
      tc.command(static_cast<msg::TelecommandId>(c.command));
      tc.exec_time_ns(c.exec_time_ns);
      for (double a : c.args) tc.args().push_back(a);
      tc.crc32(c.crc32);
      if (writer_->matched() < 1) {
        return {{"op", "uplink_result"}, {"ok", false},
                {"message", "nobody reads " + std::string(topics::kGroundUplink) + " in this run (no ground station?)"}};
      }
      msg::TelecommandPubSubType support;
      eprosima::fastrtps::rtps::SerializedPayload_t payload(support.getSerializedSizeProvider(&tc)());
      if (!support.serialize(&tc, &payload)) throw std::runtime_error("cannot serialize the telecommand");
      runtime::RawSample raw;
      raw.cdr.assign(payload.data, payload.data + payload.length);
      writer_->Write(&raw);
      spdlog::info("uplink from the page: #{} {} at t = {:.3f} s to spacecraft {}", c.sequence_number, link::TcName(c.command),
                   c.exec_time_ns * 1e-9, sc_id);
      return {{"op", "uplink_result"}, {"ok", true}, {"sequence_number", c.sequence_number},
              {"message", std::string("sent #") + std::to_string(c.sequence_number) + " " + link::TcName(c.command) +
                              " for t = " + std::to_string(c.exec_time_ns / 1000000000) + " s"}};
    } catch (const std::exception& e) {
      return {{"op", "uplink_result"}, {"ok", false}, {"message", e.what()}};
    }
  }

 private:
  const runtime::Scenario& sc_;
  std::unique_ptr<runtime::BusWriter> writer_;
  std::string refusal_;
};

int RunLive(const std::string& scenario_path, std::string run_id, bool taps, int port, const std::string& identity) {
  const runtime::Scenario sc = runtime::LoadScenario(scenario_path);
  if (run_id.empty()) {
    const char* env = std::getenv("SATSIM_RUN_ID");
    run_id = env ? env : "";
  }
  static const recorder::IdlSchema schema = recorder::IdlSchema::Parse(kSatsimIdl);
  // The run's topics: the nodes' outputs and the clock's step_begin.
  std::map<std::string, const runtime::TypeOps*> topics;
  std::map<std::string, runtime::QosKind> qos_of;
  topics[topics::kStepBegin] = &runtime::MessageTraits<msg::StepBegin>::Ops();
  qos_of[topics::kStepBegin] = runtime::QosKind::kClock;
  for (const auto& node : nodes::ValidateWiring(sc)) {
    for (const auto& p : node.ports) {
      if (p.direction != runtime::PortDecl::kOut) continue;
      topics[p.topic] = p.ops;
      qos_of[p.topic] = p.qos;
    }
  }
  std::vector<std::string> names;
  for (const auto& [t, ops] : topics) names.push_back(t);
  console::HubOptions ho;
  ho.epoch_unix_ns = astro::Epoch::FromIsoUtc(sc.epoch_utc).UnixTimeNs();
  ho.event_topics = EventTopics();
  json fleet = json::object();
  for (const auto& c : sc.spacecraft) fleet[c.name] = c.id;
  ho.page_hello = {{"scenario", sc.name}, {"mode", "live"}, {"epoch_utc", sc.epoch_utc}, {"run_id", run_id},
                   {"duration_s", sc.duration_ns * 1e-9}, {"spacecraft", SpacecraftList(fleet, sc.spacecraft_id)},
                   {"figures", FiguresJson(names)}, {"telecommands", TelecommandNames(schema)}};
  console::Hub hub(schema, ho);
  std::map<std::string, uint32_t> channel;
  for (const auto& [t, ops] : topics) channel[t] = hub.AddChannel(t, ops->type_name);

  runtime::DdsOptions dds = runtime::RunToolOptions(sc, "satsim-console", run_id);
  dds.best_effort_readers = true;   // the run never waits for the console
  dds.identity_dir = identity;
  runtime::DdsBus bus(dds);
  Uplinker uplinker(bus, sc);
  std::vector<std::unique_ptr<runtime::BusReader>> readers;
  std::vector<std::unique_ptr<TopicSink>> sinks;
  TopicSink* clock_sink = nullptr;
  for (const auto& [t, ops] : topics) {
    const bool clock = t == topics::kStepBegin;
    // Taps: only the clock's step_begin directly (the taps carry the rest); else every topic.
    if (taps && !clock) continue;
    sinks.push_back(std::make_unique<TopicSink>(&hub, channel[t], clock));
    if (clock) clock_sink = sinks.back().get();
    readers.push_back(bus.CreateReader(t, ops->raw_ops(), qos_of[t], sinks.back().get()));
  }
  hub.SetPageRequestHandler([&](int client, const json& req) {
    const std::string op = req["op"].get<std::string>();
    if (op == "uplink") {
      std::map<std::string, double> v;
      int64_t now_ns = 0;
      if (hub.LatestValues(topics::kStepBegin, 0, &v) && v.count("header.sim_time_ns")) now_ns = static_cast<int64_t>(v["header.sim_time_ns"]);
      // The next sequence number: after the highest the console has seen uplinked or on the FSW's topic.
      const double last = std::max(hub.MaxEventValue(topics::kTelecommand, "sequence_number"),
                                   hub.MaxEventValue(topics::kGroundUplink, "sequence_number"));
      hub.SendTo(client, uplinker.Send(req, now_ns, static_cast<uint32_t>(last)));
    } else {
      hub.SendTo(client, {{"op", "error"}, {"message", "op '" + op + "' is not known to a live console"}});
    }
  });
  console::WebServer server(hub, "127.0.0.1", port, PageFiles());
  std::printf("[satsim-console] %s (run %s of %s): http://127.0.0.1:%d/ (Foxglove: ws://127.0.0.1:%d/)\n",
              taps ? "taps" : "topics", run_id.empty() ? "-" : run_id.c_str(), sc.name.c_str(), server.port(), server.port());
  std::fflush(stdout);
  hub.SetStatusExtra({{"uplink", uplinker.enabled()}});
  TapSink tap_sink(&hub);
  bool taps_open = false;
  auto last_log = Clock::now();
  while (!g_stop) {
    // The taps once the run has started: the clock has waited for the recorder's READY by then, so the
    // recorder has matched every tap before this reader can (a tap's first batches wait for its first match).
    if (taps && !taps_open && clock_sink && clock_sink->started) {
      for (const auto& p : sc.Processes()) {
        if (sc.IsExternalProcess(p)) continue;
        readers.push_back(bus.CreateReader(std::string(topics::kRecordTap) + "/" + p,
                                           runtime::MessageTraits<msg::TapBatch>::Ops(), runtime::QosKind::kCommand,
                                           &tap_sink));
      }
      taps_open = true;
      spdlog::info("the run has started: reading the taps of {} processes", sc.Processes().size());
    }
    FlushWithFigures(hub);
    if (Clock::now() - last_log > std::chrono::seconds(10)) {
      const auto st = hub.stats();
      uint64_t lost = tap_sink.lost();
      for (const auto& r : readers) lost += r->lost();
      spdlog::info("{} samples, {} Foxglove frames, {} clients, {} frames dropped for slow clients, {} samples missed",
                   st.published, st.foxglove_frames, st.clients, st.dropped, lost);
      last_log = Clock::now();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  readers.clear();
  const auto st = hub.stats();
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  spdlog::info("console stopped: {} samples shown, {} frames dropped for slow clients, {} Foxglove frames; CPU {:.2f} s "
               "user, {:.2f} s system", st.published, st.dropped, st.foxglove_frames,
               ru.ru_utime.tv_sec + ru.ru_utime.tv_usec * 1e-6, ru.ru_stime.tv_sec + ru.ru_stime.tv_usec * 1e-6);
  return 0;
}

// ------------------------------------------------------------------------------------------ recording
int RunRecording(const std::string& path, int port, double speed) {
  recorder::RecordingReader rec(path);
  const std::string idl = rec.Meta("idl");
  static recorder::IdlSchema schema;
  schema = recorder::IdlSchema::Parse(idl.empty() ? std::string(kSatsimIdl) : idl);
  const std::vector<recorder::TopicRow> rows = rec.Topics();
  int64_t t0 = INT64_MAX, t1 = INT64_MIN;
  std::vector<std::string> names;
  for (const auto& r : rows) {
    const auto s = rec.Stats(r.id);
    if (s.count == 0) continue;
    t0 = std::min(t0, s.first_ns);
    t1 = std::max(t1, s.last_ns);
    names.push_back(r.name);
  }
  if (t0 > t1) throw std::runtime_error(path + " holds no messages: nothing to play");
  if (!rec.indexed()) spdlog::warn("{} has no index (the recorder did not close it): seeks will be slow", path);
  console::HubOptions ho;
  const std::string epoch = rec.Meta("epoch_utc");
  ho.epoch_unix_ns = astro::Epoch::FromIsoUtc(epoch).UnixTimeNs();
  ho.event_topics = EventTopics();
  const std::string fleet_text = rec.Meta("spacecraft");
  const json fleet = fleet_text.empty() ? json::object() : json::parse(fleet_text, nullptr, false);
  ho.page_hello = {{"scenario", rec.Meta("scenario")}, {"mode", "recording"}, {"epoch_utc", epoch}, {"file", path},
                   {"run_id", rec.Meta("run_id")}, {"t0_s", t0 * 1e-9}, {"t1_s", t1 * 1e-9},
                   {"spacecraft", SpacecraftList(fleet.is_discarded() ? json::object() : fleet, 1)},
                   {"figures", FiguresJson(names)}};
  console::Hub hub(schema, ho);
  std::map<int64_t, uint32_t> channel;   // topic id -> channel
  std::set<int64_t> event_ids;
  for (const auto& r : rows) {
    try {
      channel[r.id] = hub.AddChannel(r.name, r.type_name);
      if (ho.event_topics.count(r.name)) event_ids.insert(r.id);
    } catch (const std::exception& e) {
      spdlog::warn("{}: topic {} ({}) not shown: {}", path, r.name, r.type_name, e.what());
    }
  }
  // The playback's state, changed by the pages.
  std::mutex mutex;
  int64_t cursor = t0;
  bool playing = false;   // (from the first client on: a recording opened with nobody looking stays at its start)
  bool started = false;
  bool seek_pending = true;   // (the first "seek" is the start)
  const auto state = [&]() {
    return json{{"op", "playback"}, {"t_s", cursor * 1e-9}, {"t0_s", t0 * 1e-9}, {"t1_s", t1 * 1e-9}, {"speed", speed},
                {"playing", playing}};
  };
  hub.SetPageRequestHandler([&](int client, const json& req) {
    const std::string op = req["op"].get<std::string>();
    std::lock_guard<std::mutex> lock(mutex);
    if (op == "seek" && req.contains("t_s") && req["t_s"].is_number()) {
      cursor = std::clamp(static_cast<int64_t>(req["t_s"].get<double>() * 1e9), t0, t1);
      seek_pending = true;
    } else if (op == "play") {
      playing = true;
      if (cursor >= t1) cursor = t0, seek_pending = true;
    } else if (op == "pause") {
      playing = false;
    } else if (op == "speed" && req.contains("x") && req["x"].is_number() && req["x"].get<double>() > 0 &&
               req["x"].get<double>() <= 1e7) {
      speed = req["x"].get<double>();
    } else {
      hub.SendTo(client, {{"op", "error"}, {"message", "a recording's console knows seek {t_s}, play, pause and speed {x "
                                                       "in (0, 1e7]}; got " + req.dump()}});
      return;
    }
    hub.SendToPages(state());
  });
  console::WebServer server(hub, "127.0.0.1", port, PageFiles());
  std::printf("[satsim-console] recording %s (%s, %.0f s of sim time): http://127.0.0.1:%d/ (Foxglove: ws://127.0.0.1:%d/)\n",
              path.c_str(), rec.Meta("scenario").c_str(), (t1 - t0) * 1e-9, server.port(), server.port());
  std::fflush(stdout);
  const auto tick = std::chrono::milliseconds(50);
  uint64_t step = 0;   // the newest step played
  auto last_flush = Clock::now();
  while (!g_stop) {
    int64_t from, to;
    bool seek;
    if (!started && hub.stats().clients > 0) {
      std::lock_guard<std::mutex> lock(mutex);
      started = playing = true;
      spdlog::info("the first client: playing from t = {:.3f} s at {:g}x", cursor * 1e-9, speed);
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      seek = seek_pending;
      seek_pending = false;
      from = cursor;
      to = playing ? std::min(t1, cursor + static_cast<int64_t>(speed * 0.05 * 1e9)) : cursor;
      if (playing) cursor = to == t1 ? t1 : to + 1;
      if (playing && to == t1) playing = false;
    }
    if (seek) {
      // The state at the cursor: every event up to it, the newest sample of every other topic before it.
      hub.ResetPageState(from * 1e-9);
      for (const auto& [id, ch] : channel) {
        if (event_ids.count(id)) {
          rec.ForEach(id, t0, from - 1, [&](const recorder::MessageRow& m) {
            hub.Publish(ch, m.sim_time_ns, m.payload.data(), m.payload.size());
          });
        } else {
          recorder::MessageRow last;
          bool any = false;
          rec.ForEach(id, std::max<int64_t>(t0, from - 3600000000000LL), from - 1, [&](const recorder::MessageRow& m) {
            last = m;
            any = true;
          });
          if (any) hub.Publish(ch, last.sim_time_ns, last.payload.data(), last.payload.size());
        }
      }
      step = 0;
      hub.SetTime(from, 0);
      hub.SendToPages(state());
    }
    if (to > from || (to == from && seek)) {
      rec.ForEach(0, from, to, [&](const recorder::MessageRow& m) {
        auto it = channel.find(m.topic_id);
        if (it != channel.end()) hub.Publish(it->second, m.sim_time_ns, m.payload.data(), m.payload.size());
        step = std::max(step, m.step);
      });
      hub.SetTime(to, step);
      if (to == t1) hub.SendToPages(state());
    }
    if (Clock::now() - last_flush >= std::chrono::milliseconds(100)) {
      FlushWithFigures(hub);
      json st;
      {
        std::lock_guard<std::mutex> lock(mutex);
        st = state();
      }
      hub.SendToPages(st, false);   // (the slider of a page that connected since, or that missed one)
      last_flush = Clock::now();
    }
    std::this_thread::sleep_for(tick);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  prctl(PR_SET_PDEATHSIG, SIGTERM);   // (started by the launcher: its end is ours)
  CLI::App app{"satsim-console: the live console of a run or a recording (Foxglove WebSocket protocol and a page)"};
  std::string scenario_path, recording, run_id, identity;
  int port = 8765;
  bool taps = false;
  double speed = 1000;
  auto* s = app.add_option("--scenario", scenario_path, "a running run's scenario");
  auto* r = app.add_option("--recording", recording, "a finished run's record.db")->excludes(s);
  app.add_option("--run-id", run_id, "the run (default: $SATSIM_RUN_ID, which the launcher sets)")->needs(s);
  app.add_flag("--taps", taps, "read the node processes' recording taps (a lockstep run that records) instead of every topic")
      ->needs(s);
  app.add_option("--identity", identity, "a secured run: the identity folder to join with (docs/security.md)")->needs(s);
  app.add_option("--port", port, "the loopback port (0: any free one)")->check(CLI::Range(0, 65535));
  app.add_option("--speed", speed, "a recording's playback speed: sim seconds per second")->needs(r)->check(CLI::Range(1e-3, 1e7));
  CLI11_PARSE(app, argc, argv);
  runtime::InitLogging("satsim-console");
  if (scenario_path.empty() && recording.empty()) {
    std::fprintf(stderr, "satsim-console: give --scenario (a running run) or --recording (a record.db)\n");
    return 2;
  }
  // Beside a lockstep loop: yield the cores to it (the run never waits for the console).
  if (!scenario_path.empty() && setpriority(PRIO_PROCESS, 0, 10) != 0) spdlog::debug("nice 10 refused");
  std::signal(SIGTERM, OnSignal);
  std::signal(SIGINT, OnSignal);
  std::signal(SIGPIPE, SIG_IGN);
  try {
    return recording.empty() ? RunLive(scenario_path, run_id, taps, port, identity) : RunRecording(recording, port, speed);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    std::fprintf(stderr, "satsim-console: %s\n", e.what());
    return 1;
  }
}
