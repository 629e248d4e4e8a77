// The Foxglove WebSocket protocol v1 (subprotocol "foxglove.websocket.v1", github.com/foxglove/ws-protocol
// docs/spec.md), the parts satsim's console serves: Server Info, Advertise, Unadvertise and Status (JSON,
// server to client), Subscribe and Unsubscribe (JSON, client to server), Message Data (opcode 0x01) and
// Time (0x02) binary frames, every integer little-endian. No sockets here: what goes into a frame and
// what a client's frame asks for, so that both can be tested against the specification's examples.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace satsim::console {

inline constexpr const char* kFoxgloveSubprotocol = "foxglove.websocket.v1";

// One channel: a DDS topic as Foxglove sees it. encoding "cdr" (the sample as on the wire, with its
// 4-byte encapsulation header), schemaEncoding "omgidl", schema = the type's self-contained IDL.
struct Channel {
  uint32_t id = 0;
  std::string topic;
  std::string schema_name;   // "satsim::msg::PlantTruth"
  std::string schema;        // IDL text
};

std::string ServerInfoJson(const std::string& name, const std::vector<std::string>& capabilities,
                           const std::map<std::string, std::string>& metadata, const std::string& session_id);
std::string AdvertiseJson(const std::vector<Channel>& channels);
std::string UnadvertiseJson(const std::vector<uint32_t>& channel_ids);
// level: 0 info, 1 warning, 2 error.
std::string StatusJson(int level, const std::string& message);

// Binary frames.
std::string MessageDataFrame(uint32_t subscription_id, uint64_t timestamp_ns, const uint8_t* payload, size_t size);
std::string TimeFrame(uint64_t timestamp_ns);

// A client's text frame, read as untrusted input.
struct ClientRequest {
  enum Op { kSubscribe, kUnsubscribe, kUnsupported } op = kUnsupported;
  std::vector<std::pair<uint32_t, uint32_t>> subscriptions;   // kSubscribe: (subscription id, channel id)
  std::vector<uint32_t> subscription_ids;                     // kUnsubscribe
  std::string name;                                           // the op as sent
};
class ProtocolError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
inline constexpr size_t kMaxClientFrameBytes = 1u << 20;   // a client's JSON frame
inline constexpr size_t kMaxSubscriptionsPerRequest = 4096;
// ProtocolError naming the field and the limit for what is not JSON, has no "op", or a malformed list.
ClientRequest ParseClientRequest(const std::string& text);

}  // namespace satsim::console
