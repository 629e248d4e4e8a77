// The Foxglove WebSocket protocol v1 as the specification (foxglove/ws-protocol docs/spec.md) lays it out:
// the binary frames byte by byte, the JSON messages field by field, and the client's requests, hostile ones too.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "satsim/console/foxglove.h"
#include "satsim/console/web_server.h"

using namespace satsim::console;
using nlohmann::json;

TEST(Foxglove, MessageDataFrameIsOpcodeSubscriptionTimestampPayloadLittleEndian) {
  const uint8_t payload[] = {0x00, 0x01, 0x00, 0x00, 0xAB};
  const std::string f = MessageDataFrame(0x04030201u, 0x0807060504030201ull, payload, sizeof payload);
  ASSERT_EQ(f.size(), 1u + 4 + 8 + sizeof payload);
  const std::string want("\x01\x01\x02\x03\x04\x01\x02\x03\x04\x05\x06\x07\x08\x00\x01\x00\x00\xAB", 18);
  EXPECT_EQ(f, want);
}

TEST(Foxglove, TimeFrameIsOpcode2AndTheTimestamp) {
  EXPECT_EQ(TimeFrame(1675789422160000000ull),
            std::string("\x02", 1) + std::string("\x00\x34\x34\xca\x99\x99\x41\x17", 8));
}

TEST(Foxglove, ServerInfoAndAdvertiseCarryTheSpecifiedFields) {
  const json info = json::parse(ServerInfoJson("example server", {"time"}, {{"key", "value"}}, "1675789422160"));
  EXPECT_EQ(info["op"], "serverInfo");
  EXPECT_EQ(info["name"], "example server");
  EXPECT_EQ(info["capabilities"], json::array({"time"}));
  EXPECT_EQ(info["metadata"]["key"], "value");
  EXPECT_EQ(info["sessionId"], "1675789422160");
  Channel c{3, "satsim/plant/truth", "satsim::msg::PlantTruth", "module satsim { };"};
  const json adv = json::parse(AdvertiseJson({c}));
  EXPECT_EQ(adv["op"], "advertise");
  ASSERT_EQ(adv["channels"].size(), 1u);
  const json& ch = adv["channels"][0];
  EXPECT_EQ(ch["id"], 3);
  EXPECT_EQ(ch["topic"], "satsim/plant/truth");
  EXPECT_EQ(ch["encoding"], "cdr");
  EXPECT_EQ(ch["schemaName"], "satsim::msg::PlantTruth");
  EXPECT_EQ(ch["schemaEncoding"], "omgidl");
  EXPECT_EQ(ch["schema"], "module satsim { };");
  EXPECT_EQ(json::parse(UnadvertiseJson({1, 2})), json::parse(R"({"op":"unadvertise","channelIds":[1,2]})"));
  EXPECT_EQ(json::parse(StatusJson(0, "Some info")), json::parse(R"({"op":"status","level":0,"message":"Some info"})"));
}

TEST(Foxglove, ParsesTheSpecificationsSubscribeAndUnsubscribeExamples) {
  const ClientRequest s = ParseClientRequest(R"({"op": "subscribe", "subscriptions": [{ "id": 0, "channelId": 3 },
                                                 { "id": 1, "channelId": 5 }]})");
  EXPECT_EQ(s.op, ClientRequest::kSubscribe);
  ASSERT_EQ(s.subscriptions.size(), 2u);
  EXPECT_EQ(s.subscriptions[0], std::make_pair(0u, 3u));
  EXPECT_EQ(s.subscriptions[1], std::make_pair(1u, 5u));
  const ClientRequest u = ParseClientRequest(R"({"op": "unsubscribe", "subscriptionIds": [0, 1]})");
  EXPECT_EQ(u.op, ClientRequest::kUnsubscribe);
  EXPECT_EQ(u.subscription_ids, (std::vector<uint32_t>{0, 1}));
  EXPECT_EQ(ParseClientRequest(R"({"op": "getParameters", "parameterNames": []})").op, ClientRequest::kUnsupported);
}

TEST(Foxglove, HostileClientFramesGetAnErrorNamingTheField) {
  const auto error_of = [](const std::string& text) {
    try {
      ParseClientRequest(text);
    } catch (const ProtocolError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error_of("not json").find("not a JSON object"), std::string::npos);
  EXPECT_NE(error_of("[1,2]").find("not a JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"subscriptions": []})").find("\"op\""), std::string::npos);
  EXPECT_NE(error_of(R"({"op": "subscribe"})").find("subscriptions"), std::string::npos);
  EXPECT_NE(error_of(R"({"op": "subscribe", "subscriptions": [{"id": -1, "channelId": 1}]})").find("id"), std::string::npos);
  EXPECT_NE(error_of(R"({"op": "subscribe", "subscriptions": [{"id": 4294967296, "channelId": 1}]})").find("32-bit"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"op": "subscribe", "subscriptions": [{"id": 1.5, "channelId": 1}]})").find("unsigned"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"op": "unsubscribe", "subscriptionIds": ["a"]})").find("subscriptionIds"), std::string::npos);
  EXPECT_NE(error_of(std::string(kMaxClientFrameBytes + 1, ' ')).find("at most"), std::string::npos);
  json many = {{"op", "subscribe"}, {"subscriptions", json::array()}};
  for (size_t i = 0; i <= kMaxSubscriptionsPerRequest; ++i) many["subscriptions"].push_back({{"id", i}, {"channelId", 1}});
  EXPECT_NE(error_of(many.dump()).find("at most"), std::string::npos);
}

// The WebSocket frames the console writes itself (several in one write), against RFC 6455 section 5.7's
// examples of unmasked frames.
TEST(WebSocketFrame, MatchesTheRfc6455Examples) {
  std::string out;
  AppendWebSocketFrame(out, false, "Hello");
  EXPECT_EQ(out, std::string("\x81\x05\x48\x65\x6c\x6c\x6f", 7));
  out.clear();
  AppendWebSocketFrame(out, true, std::string(256, 'x'));
  ASSERT_EQ(out.size(), 4u + 256);
  EXPECT_EQ(out.substr(0, 4), std::string("\x82\x7E\x01\x00", 4));
  out.clear();
  AppendWebSocketFrame(out, true, std::string(65536, 'x'));
  ASSERT_EQ(out.size(), 10u + 65536);
  EXPECT_EQ(out.substr(0, 10), std::string("\x82\x7F\x00\x00\x00\x00\x00\x01\x00\x00", 10));
  out.clear();
  AppendWebSocketFrame(out, true, std::string(125, 'x'));   // the largest 7-bit length
  EXPECT_EQ(out.substr(0, 2), std::string("\x82\x7D", 2));
}
