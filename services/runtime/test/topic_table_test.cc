// The one topic table (topics.h) against the three other places that name topics and types: the type
// registry (message_traits.h), the IDL, and the ICD (docs/icd.md). Any one of them changed alone fails here.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "satsim/runtime/message_traits.h"
#include "satsim/runtime/topic_table.h"

using namespace satsim::runtime;

namespace {

std::string Read(const std::string& relative) {
  std::ifstream f(std::string(SATSIM_SOURCE_DIR_DEFAULT) + "/" + relative);
  std::stringstream ss;
  ss << f.rdbuf();
  EXPECT_FALSE(ss.str().empty()) << relative;
  return ss.str();
}

std::set<std::string> RegisteredTypes() {
  std::set<std::string> all;
#define SATSIM_NAME(T) all.insert("satsim::msg::" #T);
  SATSIM_ALL_MESSAGE_TYPES(SATSIM_NAME)
  SATSIM_NAME(TapBatch)
  SATSIM_NAME(Frame)
#undef SATSIM_NAME
  return all;
}

}  // namespace

TEST(TopicTable, EveryRowsTypeIsRegisteredAndEveryRegisteredTypeHasATopic) {
  std::set<std::string> used;
  for (const auto& r : TopicTable()) {
    EXPECT_TRUE(RegisteredTypes().count(r.type_name)) << r.topic << ": " << r.type_name;
    used.insert(r.type_name);
  }
  for (const auto& t : RegisteredTypes()) EXPECT_TRUE(used.count(t)) << t << " has no topic in topics.h";
}

TEST(TopicTable, TheIdlDeclaresEveryTypeWithItsKeyAndHeader) {
  const std::string idl = Read("idl/satsim.idl");
  std::set<std::string> keyed;
  const std::regex keyed_struct(R"(struct\s+(\w+)\s*\{[^}]*?@key\s+unsigned\s+short\s+spacecraft_id;[^;]*?\n\s*MsgHeader\s+header;)");
  for (std::sregex_iterator it(idl.begin(), idl.end(), keyed_struct), end; it != end; ++it) {
    keyed.insert("satsim::msg::" + (*it)[1].str());
  }
  EXPECT_EQ(keyed, RegisteredTypes()) << "the IDL's topic types (key + header) and message_traits.h differ";
}

TEST(TopicTable, TheIcdListsEveryTopicWithItsTypeAndQos) {
  const std::string icd = Read("docs/icd.md");
  // | `satsim/...` | Type ... | publisher | subscribers | qos | rate |
  std::map<std::string, std::pair<std::string, std::string>> rows;
  std::istringstream in(icd);
  for (std::string line; std::getline(in, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, std::regex(R"(^\| `(satsim/[^`]+)` \| (\w+)[^|]*\|[^|]*\|[^|]*\| (\w+) \|)"))) continue;
    std::string topic = m[1];
    const auto at = topic.find("/<");
    if (at != std::string::npos) topic = topic.substr(0, at);
    EXPECT_FALSE(rows.count(topic)) << topic << " twice in docs/icd.md";
    rows[topic] = {"satsim::msg::" + m[2].str(), m[3]};
  }
  ASSERT_GT(rows.size(), 20u) << "docs/icd.md's tables were not read";
  for (const auto& r : TopicTable()) {
    auto it = rows.find(r.topic);
    if (it == rows.end()) {
      ADD_FAILURE() << r.topic << " (topics.h) is not in docs/icd.md";
      continue;
    }
    EXPECT_EQ(it->second.first, r.type_name) << r.topic;
    EXPECT_EQ(it->second.second, QosKindName(r.qos)) << r.topic;
    rows.erase(it);
  }
  for (const auto& [topic, rest] : rows) ADD_FAILURE() << topic << " is in docs/icd.md but not in topics.h";
}

TEST(TopicTable, PerProcessTopicsMatchOneLevelBelowTheirPrefix) {
  ASSERT_NE(FindTopicRow("satsim/clock/step_done/fsw"), nullptr);
  EXPECT_STREQ(FindTopicRow("satsim/clock/step_done/fsw")->constant, "kStepDone");
  EXPECT_EQ(FindTopicRow("satsim/clock/step_done"), nullptr);
  EXPECT_EQ(FindTopicRow("satsim/clock/step_done/a/b"), nullptr);
  EXPECT_STREQ(FindTopicRow("satsim/tc")->constant, "kTelecommand");
  EXPECT_EQ(FindTopicRow("satsim/unknown"), nullptr);
}
