#include "satsim/runtime/topic_table.h"

#include <algorithm>

#include "satsim/runtime/topics.h"

namespace satsim::runtime {

// A QoS kind misspelt in topics.h fails the build here, naming the row.
#define SATSIM_TOPIC_QOS_CHECK(k, topic, type, qos, prefix) \
  static_assert(IsQosKindName(#qos), "topics.h: " #k " has a QoS kind '" #qos "' that is not clock, command, state or data");
SATSIM_TOPICS(SATSIM_TOPIC_QOS_CHECK)
#undef SATSIM_TOPIC_QOS_CHECK

const std::vector<TopicRow>& TopicTable() {
  static const std::vector<TopicRow> rows = {
#define SATSIM_TOPIC_ROW(k, topic, type, qos, prefix) \
  {#k, topic, "satsim::msg::" #type, QosKindFromName(#qos), prefix},
      SATSIM_TOPICS(SATSIM_TOPIC_ROW)
#undef SATSIM_TOPIC_ROW
  };
  return rows;
}

const TopicRow* FindTopicRow(const std::string& topic) {
  for (const auto& r : TopicTable()) {
    const std::string t = r.topic;
    if (!r.per_process && topic == t) return &r;
    if (r.per_process && topic.size() > t.size() + 1 && topic.compare(0, t.size() + 1, t + "/") == 0 &&
        topic.find('/', t.size() + 1) == std::string::npos) {
      return &r;
    }
  }
  return nullptr;
}

const std::vector<std::string>& TelecommandPathTopics() {
  static const std::vector<std::string> topics = {topics::kTelecommand, topics::kTelecommandAck, topics::kGroundUplink,
                                                  topics::kGroundUplinkImmediate, topics::kGroundUplinkStatus};
  return topics;
}

bool FrameableTopic(const std::string& topic, QosKind qos) {
  if (qos == QosKind::kState) return false;
  const auto& path = TelecommandPathTopics();
  return std::find(path.begin(), path.end(), topic) == path.end();
}

}  // namespace satsim::runtime
