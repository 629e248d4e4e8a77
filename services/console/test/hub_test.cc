// The console's hub without sockets: clients are queues whose frames the test reads. Subscriptions give
// exactly the subscribed samples, byte for byte, stamped with their UTC time; pages get decoded values,
// events and the figures; a slow client loses frames (counted) and never blocks the source.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "satsim/console/figures.h"
#include "satsim/console/hub.h"
#include "../../recorder/test/cdr_serialize.h"
#include "satsim/runtime/message_traits.h"
#include "satsim_idl_text.h"

using namespace satsim;
using namespace satsim::console;
using nlohmann::json;

namespace {

template <class T>
std::vector<uint8_t> Serialize(T& sample) {
  return test::SerializeCdr(sample);
}

const recorder::IdlSchema& Schema() {
  static const recorder::IdlSchema s = recorder::IdlSchema::Parse(kSatsimIdl);
  return s;
}

// A client whose frames the test collects.
struct Collector {
  std::mutex mutex;
  std::vector<std::pair<bool, std::string>> frames;
  std::atomic<bool> block{false};
  ClientQueue::WriteFn Fn() {
    return [this](const std::vector<ClientQueue::Frame>& batch) {
      while (block) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::lock_guard<std::mutex> lock(mutex);
      frames.insert(frames.end(), batch.begin(), batch.end());
      return true;
    };
  }
  // Waits until `n` frames have come (at most 5 s).
  std::vector<std::pair<bool, std::string>> Wait(size_t n) {
    for (int i = 0; i < 500; ++i) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (frames.size() >= n) return frames;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::lock_guard<std::mutex> lock(mutex);
    return frames;
  }
  std::vector<json> Json() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<json> out;
    for (const auto& [binary, f] : frames) {
      if (!binary) out.push_back(json::parse(f));
    }
    return out;
  }
};

msg::PlantTruth Truth(uint16_t sc, int64_t t_ns) {
  msg::PlantTruth t;
  t.spacecraft_id(sc);
  t.header().sim_time_ns(t_ns);
  t.header().source_node("plant");
  t.p_NB_N({7.0e6, 0, 0});
  t.v_NB_N({0, 7.5e3, 0});
  t.q_NB({1, 0, 0, 0});
  t.panel_angle(0.25);
  return t;
}

}  // namespace

TEST(ConsoleHub, FoxgloveClientGetsServerInfoAdvertiseAndExactlyItsSubscribedSamples) {
  HubOptions o;
  o.epoch_unix_ns = 1'000'000'000'000'000'000LL;
  Hub hub(Schema(), o);
  const uint32_t truth = hub.AddChannel("satsim/plant/truth", "satsim::msg::PlantTruth");
  const uint32_t env = hub.AddChannel("satsim/plant/environment", "satsim::msg::Environment");
  Collector c;
  const int id = hub.Connect(kFoxgloveSubprotocol, c.Fn());
  auto frames = c.Wait(2);
  ASSERT_GE(frames.size(), 2u);
  const json info = json::parse(frames[0].second), adv = json::parse(frames[1].second);
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["capabilities"], json::array({"time"}));
  ASSERT_EQ(adv["channels"].size(), 2u);
  EXPECT_EQ(adv["channels"][0]["schemaName"], "satsim::msg::PlantTruth");
  EXPECT_NE(adv["channels"][0]["schema"].get<std::string>().find("struct MsgHeader"), std::string::npos);
  hub.OnText(id, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 7}, {"channelId", truth}}}}}.dump());
  auto t = Truth(1, 5'000'000'000);
  const auto bytes = Serialize(t);
  auto e = msg::Environment();
  const auto env_bytes = Serialize(e);
  hub.Publish(env, 5'000'000'000, env_bytes.data(), env_bytes.size());   // not subscribed: nothing
  hub.Publish(truth, 5'000'000'000, bytes.data(), bytes.size());
  frames = c.Wait(3);
  ASSERT_EQ(frames.size(), 3u);
  ASSERT_TRUE(frames[2].first);
  EXPECT_EQ(frames[2].second, MessageDataFrame(7, o.epoch_unix_ns + 5'000'000'000, bytes.data(), bytes.size()));
  // Unsubscribed: no more frames; a bad request gets a status naming it, the connection stays.
  hub.OnText(id, R"({"op":"unsubscribe","subscriptionIds":[7]})");
  hub.Publish(truth, 6'000'000'000, bytes.data(), bytes.size());
  hub.OnText(id, R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":99}]})");
  hub.OnText(id, "{");
  frames = c.Wait(5);
  ASSERT_EQ(frames.size(), 5u);
  EXPECT_NE(frames[3].second.find("channel 99 is not advertised"), std::string::npos) << frames[3].second;
  EXPECT_EQ(json::parse(frames[4].second)["level"], 2);
  // A channel added later is advertised to the connected client.
  hub.AddChannel("satsim/tc", "satsim::msg::Telecommand");
  frames = c.Wait(6);
  ASSERT_EQ(frames.size(), 6u);
  EXPECT_EQ(json::parse(frames[5].second)["channels"][0]["topic"], "satsim/tc");
  hub.Disconnect(id);
}

TEST(ConsoleHub, PageGetsHelloDecodedNewestSamplesEventsAndFigures) {
  HubOptions o;
  o.event_topics = {"satsim/tc/ack"};
  o.page_hello = {{"scenario", "test"}};
  Hub hub(Schema(), o);
  const uint32_t truth = hub.AddChannel("satsim/plant/truth", "satsim::msg::PlantTruth");
  const uint32_t ack = hub.AddChannel("satsim/tc/ack", "satsim::msg::TelecommandAck");
  Collector c;
  hub.Connect(kPageSubprotocol, c.Fn());
  c.Wait(1);
  // Many samples of one (topic, spacecraft) between two flushes: the page gets the newest only.
  for (int i = 0; i < 100; ++i) {
    auto t = Truth(2, i * 1'000'000'000LL);
    const auto b = Serialize(t);
    hub.Publish(truth, t.header().sim_time_ns(), b.data(), b.size());
  }
  msg::TelecommandAck a;
  a.spacecraft_id(2);
  a.sequence_number(41);
  a.accepted(false);
  a.reason("args[0] = 9: must be in 0..4");
  const auto ab = Serialize(a);
  hub.Publish(ack, 0, ab.data(), ab.size());
  hub.SetTime(99'000'000'000, 99);
  hub.FlushPages();
  c.Wait(4);
  const auto msgs = c.Json();
  ASSERT_GE(msgs.size(), 4u);
  EXPECT_EQ(msgs[0]["op"], "hello");
  EXPECT_EQ(msgs[0]["scenario"], "test");
  EXPECT_EQ(msgs[0]["topics"].size(), 2u);
  EXPECT_EQ(msgs[1]["op"], "events");
  EXPECT_EQ(msgs[1]["items"][0]["v"]["sequence_number"], 41);
  EXPECT_EQ(msgs[1]["items"][0]["v"]["accepted"], false);
  EXPECT_EQ(msgs[1]["items"][0]["v"]["reason"], "args[0] = 9: must be in 0..4");
  EXPECT_EQ(msgs[2]["op"], "samples");
  bool truth_seen = false;
  for (const auto& it : msgs[2]["items"]) {
    if (it["topic"] != "satsim/plant/truth") continue;
    truth_seen = true;
    EXPECT_EQ(it["sc"], 2);
    EXPECT_DOUBLE_EQ(it["t"].get<double>(), 99.0);
    EXPECT_DOUBLE_EQ(it["v"]["p_NB_N[0]"].get<double>(), 7.0e6);
  }
  EXPECT_TRUE(truth_seen);
  EXPECT_EQ(msgs[3]["op"], "status");
  EXPECT_DOUBLE_EQ(msgs[3]["sim_time_s"].get<double>(), 99.0);
  std::map<std::string, double> v;
  ASSERT_TRUE(hub.LatestValues("satsim/plant/truth", 2, &v));
  EXPECT_DOUBLE_EQ(v["panel_angle"], 0.25);
  EXPECT_EQ(hub.SpacecraftSeen("satsim/plant/truth"), std::set<uint16_t>{2});
  // A second page, connected later, gets what happened so far.
  Collector late;
  hub.Connect(kPageSubprotocol, late.Fn());
  late.Wait(3);
  const auto lm = late.Json();
  ASSERT_GE(lm.size(), 3u);
  EXPECT_EQ(lm[1]["op"], "events");
  EXPECT_EQ(lm[2]["op"], "samples");
}

TEST(ConsoleHub, ASlowClientLosesFramesCountedAndNeverBlocksTheSource) {
  HubOptions o;
  o.client_queue_bytes = 64 * 1024;
  Hub hub(Schema(), o);
  const uint32_t truth = hub.AddChannel("satsim/plant/truth", "satsim::msg::PlantTruth");
  Collector slow;
  slow.block = true;   // its socket takes nothing
  const int id = hub.Connect(kFoxgloveSubprotocol, slow.Fn());
  hub.OnText(id, json{{"op", "subscribe"}, {"subscriptions", {{{"id", 1}, {"channelId", truth}}}}}.dump());
  auto t = Truth(1, 0);
  const auto b = Serialize(t);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < 20000; ++i) hub.Publish(truth, i, b.data(), b.size());
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const auto st = hub.stats();
  EXPECT_EQ(st.published, 20000u);
  EXPECT_GT(st.dropped, 19000u);   // 64 KiB hold ~100 frames of ~600 bytes
  EXPECT_LT(took, 30.0);           // (a blocked client would have made this wait for ever)
  slow.block = false;
  hub.Disconnect(id);
}

TEST(ConsoleFigures, PanelSunAngleHeightsAndGimbalGeometryFromTheirDefinitions) {
  // Body = inertial, panel at gamma = 0: normal +y. Sun along +y: phi = 0; along +x: 90 deg.
  Values truth = {{"q_NB[0]", 1}, {"q_NB[1]", 0}, {"q_NB[2]", 0}, {"q_NB[3]", 0}, {"panel_angle", 0},
                  {"p_NB_N[0]", 7.0e6}, {"p_NB_N[1]", 0}, {"p_NB_N[2]", 0},
                  {"v_NB_N[0]", 0}, {"v_NB_N[1]", std::sqrt(3.986004418e14 / 7.0e6)}, {"v_NB_N[2]", 0}};
  Values env = {{"u_sun_N[0]", 0}, {"u_sun_N[1]", 1}, {"u_sun_N[2]", 0}, {"gmst", M_PI / 2}};
  Values f = DeriveFigures(&truth, &env);
  EXPECT_NEAR(f.at("phi_sp_deg"), 0.0, 1e-9);
  env["u_sun_N[0]"] = 1;
  env["u_sun_N[1]"] = 0;
  f = DeriveFigures(&truth, &env);
  EXPECT_NEAR(f.at("phi_sp_deg"), 90.0, 1e-9);
  // Circular orbit of radius 7,000 km: perigee and apogee heights are both r - R_e (EGM96).
  EXPECT_NEAR(f.at("h_pi_km"), (7.0e6 - 6378136.3) / 1e3, 1e-6);
  EXPECT_NEAR(f.at("h_a_km"), (7.0e6 - 6378136.3) / 1e3, 1e-6);
  // On the inertial x axis with GMST = 90 deg: longitude -90 deg, latitude 0.
  EXPECT_NEAR(f.at("lon_deg"), -90.0, 1e-9);
  EXPECT_NEAR(f.at("lat_deg"), 0.0, 1e-9);
  EXPECT_FALSE(f.count("Psi"));   // no gimbals
  truth["gimbal_angle[0]"] = truth["gimbal_angle[1]"] = truth["gimbal_angle[2]"] = truth["gimbal_angle[3]"] = 0;
  f = DeriveFigures(&truth, nullptr);
  EXPECT_TRUE(f.count("Psi") && f.count("Delta"));
  EXPECT_FALSE(f.count("phi_sp_deg"));   // (no Sun without the environment)
  EXPECT_EQ(DefaultFigures({"satsim/dev/cmg/cmd"}).size(), 2u);
  EXPECT_EQ(DefaultFigures({"satsim/dev/mtb/cmd"})[0].column, "phi_sp_deg");
  EXPECT_EQ(DefaultFigures({"satsim/dev/thruster/cmd"})[0].column, "h_pi_km");
}
