#include "satsim/console/foxglove.h"

#include <nlohmann/json.hpp>

namespace satsim::console {

using nlohmann::json;

std::string ServerInfoJson(const std::string& name, const std::vector<std::string>& capabilities,
                           const std::map<std::string, std::string>& metadata, const std::string& session_id) {
  json j = {{"op", "serverInfo"}, {"name", name}, {"capabilities", capabilities}, {"supportedEncodings", json::array()},
            {"metadata", metadata}, {"sessionId", session_id}};
  return j.dump();
}

std::string AdvertiseJson(const std::vector<Channel>& channels) {
  json list = json::array();
  for (const auto& c : channels) {
    list.push_back({{"id", c.id}, {"topic", c.topic}, {"encoding", "cdr"}, {"schemaName", c.schema_name},
                    {"schema", c.schema}, {"schemaEncoding", "omgidl"}});
  }
  return json{{"op", "advertise"}, {"channels", list}}.dump();
}

std::string UnadvertiseJson(const std::vector<uint32_t>& channel_ids) {
  return json{{"op", "unadvertise"}, {"channelIds", channel_ids}}.dump();
}

std::string StatusJson(int level, const std::string& message) {
  return json{{"op", "status"}, {"level", level}, {"message", message}}.dump();
}

namespace {
void PutLe(std::string& out, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
uint32_t Id(const json& v, const std::string& field) {
  if (!v.is_number_unsigned() || v.get<uint64_t>() > 0xffffffffu) {
    throw ProtocolError(field + " must be an unsigned 32-bit integer, got " + v.dump());
  }
  return v.get<uint32_t>();
}
}  // namespace

std::string MessageDataFrame(uint32_t subscription_id, uint64_t timestamp_ns, const uint8_t* payload, size_t size) {
  std::string f;
  f.reserve(13 + size);
  f.push_back(0x01);
  PutLe(f, subscription_id, 4);
  PutLe(f, timestamp_ns, 8);
  f.append(reinterpret_cast<const char*>(payload), size);
  return f;
}

std::string TimeFrame(uint64_t timestamp_ns) {
  std::string f(1, 0x02);
  PutLe(f, timestamp_ns, 8);
  return f;
}

ClientRequest ParseClientRequest(const std::string& text) {
  if (text.size() > kMaxClientFrameBytes) {
    throw ProtocolError("a client frame of " + std::to_string(text.size()) + " bytes: at most " +
                        std::to_string(kMaxClientFrameBytes));
  }
  const json j = json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw ProtocolError("a client frame that is not a JSON object");
  if (!j.contains("op") || !j["op"].is_string()) throw ProtocolError("a client frame without a string \"op\"");
  ClientRequest r;
  r.name = j["op"].get<std::string>();
  if (r.name == "subscribe") {
    r.op = ClientRequest::kSubscribe;
    if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
      throw ProtocolError("subscribe: \"subscriptions\" must be an array");
    }
    if (j["subscriptions"].size() > kMaxSubscriptionsPerRequest) {
      throw ProtocolError("subscribe: " + std::to_string(j["subscriptions"].size()) + " subscriptions, at most " +
                          std::to_string(kMaxSubscriptionsPerRequest));
    }
    for (const auto& s : j["subscriptions"]) {
      if (!s.is_object() || !s.contains("id") || !s.contains("channelId")) {
        throw ProtocolError("subscribe: each subscription needs \"id\" and \"channelId\"");
      }
      r.subscriptions.emplace_back(Id(s["id"], "subscribe: id"), Id(s["channelId"], "subscribe: channelId"));
    }
  } else if (r.name == "unsubscribe") {
    r.op = ClientRequest::kUnsubscribe;
    if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
      throw ProtocolError("unsubscribe: \"subscriptionIds\" must be an array");
    }
    if (j["subscriptionIds"].size() > kMaxSubscriptionsPerRequest) {
      throw ProtocolError("unsubscribe: too many subscriptionIds (at most " + std::to_string(kMaxSubscriptionsPerRequest) + ")");
    }
    for (const auto& id : j["subscriptionIds"]) r.subscription_ids.push_back(Id(id, "unsubscribe: subscriptionIds[]"));
  }
  return r;
}

}  // namespace satsim::console
