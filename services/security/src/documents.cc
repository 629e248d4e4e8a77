#include "satsim/security/documents.h"

#include "satsim/security/pki.h"
#include "satsim/runtime/topic_table.h"

#include <cstring>

namespace satsim::security {
namespace {

// Domains 0..232 (the DDS maximum for the default port mapping): satsim's scenarios use 0..100 and the
// test suite's SATSIM_DOMAIN_ID more.
constexpr const char* kDomains = "<domains><id_range><min>0</min><max>232</max></id_range></domains>";

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Unescape(std::string s) {
  const std::pair<const char*, char> table[] = {{"&lt;", '<'}, {"&gt;", '>'}, {"&quot;", '"'}, {"&amp;", '&'}};
  for (const auto& [from, to] : table) {
    for (size_t p = s.find(from); p != std::string::npos; p = s.find(from, p + 1)) s.replace(p, std::strlen(from), 1, to);
  }
  return s;
}

std::string TopicRule(const std::string& expression, const char* metadata, const char* data) {
  return std::string("      <topic_rule>\n") +
         "        <topic_expression>" + Escape(expression) + "</topic_expression>\n"
         "        <enable_discovery_protection>true</enable_discovery_protection>\n"
         "        <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "        <enable_read_access_control>true</enable_read_access_control>\n"
         "        <enable_write_access_control>true</enable_write_access_control>\n"
         "        <metadata_protection_kind>" + metadata + "</metadata_protection_kind>\n"
         "        <data_protection_kind>" + data + "</data_protection_kind>\n"
         "      </topic_rule>\n";
}

constexpr const char* kRunPartitions = "satsim.run.*";

// The topics, in the partitions `partition` (docs/reliability.md: every endpoint of a run is in
// "satsim.run.<run id>", a fleet spacecraft's in "satsim.run.<run id>/sc<id>"; an identity is a role, for every run).
std::string TopicList(const std::set<std::string>& topics, const std::string& partition) {
  std::string s = "          <topics>\n";
  for (const auto& t : topics) s += "            <topic>" + Escape(t) + "</topic>\n";
  return s + "          </topics>\n          <partitions><partition>" + Escape(partition) + "</partition></partitions>\n";
}

// One allow rule: `publish` and `subscribe` in `partition`. (Fast DDS decides a topic by the first rule that lists
// it and checks every partition of the endpoint against that rule's: a topic is in one rule only.)
std::string AllowRule(const std::set<std::string>& publish, const std::set<std::string>& subscribe,
                      const std::string& partition) {
  std::string rule = std::string("      <allow_rule>\n        ") + kDomains + "\n";
  if (!publish.empty()) rule += "        <publish>\n" + TopicList(publish, partition) + "        </publish>\n";
  if (!subscribe.empty()) rule += "        <subscribe>\n" + TopicList(subscribe, partition) + "        </subscribe>\n";
  return rule + "      </allow_rule>\n";
}

// The text between <tag> and </tag> from `from` on, or npos.
size_t Between(const std::string& xml, const std::string& tag, size_t from, size_t* end, std::string* inner) {
  const std::string open = "<" + tag + ">", close = "</" + tag + ">";
  const size_t a = xml.find(open, from);
  if (a == std::string::npos) return std::string::npos;
  const size_t b = xml.find(close, a);
  if (b == std::string::npos) throw SecurityError("permissions document: <" + tag + "> is not closed");
  *inner = xml.substr(a + open.size(), b - a - open.size());
  *end = b + close.size();
  return a;
}

std::set<std::string> ReadTopics(const std::string& section) {
  std::set<std::string> topics;
  std::string inner;
  size_t end = 0;
  for (size_t p = 0; Between(section, "topic", p, &end, &inner) != std::string::npos; p = end) topics.insert(Unescape(inner));
  return topics;
}

}  // namespace

// The telecommand path (runtime's list: the same topics never travel in frames, which are only signed).
const std::vector<std::string>& EncryptedTopics() { return runtime::TelecommandPathTopics(); }

std::string GovernanceXml() {
  std::string rules;
  for (const auto& t : EncryptedTopics()) rules += TopicRule(t, "ENCRYPT", "ENCRYPT");
  // The rest: signed by the whole-message signature (rtps_protection_kind SIGN, below), which covers every
  // submessage of every message, DATA with its payload, HEARTBEAT, GAP, ACKNACK. Measured cheaper than
  // signing each submessage (docs/security.md); and not the payload's own SIGN: Fast DDS 2.9's sign-only
  // payload protection fails on payloads that need padding (fixed upstream in 2026, Fast-DDS PR 6498).
  rules += TopicRule("*", "NONE", "NONE");
  return std::string(
             "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
             "<!-- satsim's DDS Security governance (docs/security.md); written by `satsim security init`. -->\n"
             "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
             "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
             "  <domain_access_rules>\n"
             "    <domain_rule>\n"
             "      ") + kDomains + "\n"
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>SIGN</rtps_protection_kind>\n"
         "      <topic_access_rules>\n" + rules +
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string RoleTopics::PartitionOf(const std::string& topic) const {
  if (spacecraft == 0 || run_wide.count(topic)) return kRunPartitions;
  return std::string(kRunPartitions) + "/sc" + std::to_string(spacecraft);
}

bool RoleTopics::Covers(const RoleTopics& needed, const std::string& topic) const {
  const std::string mine = PartitionOf(topic);
  return mine == kRunPartitions || mine == needed.PartitionOf(topic);
}

std::string PermissionsXml(const RoleTopics& topics, const std::string& subject_name, const std::string& not_before,
                           const std::string& not_after) {
  // (Also with no topic: the domain is allowed, or the participant could not even be made.)
  std::string rules;
  if (topics.spacecraft == 0) {
    rules = AllowRule(topics.publish, topics.subscribe, kRunPartitions);
  } else {
    std::set<std::string> own_publish, own_subscribe, wide_publish, wide_subscribe;
    for (const auto& t : topics.publish) (topics.run_wide.count(t) ? wide_publish : own_publish).insert(t);
    for (const auto& t : topics.subscribe) (topics.run_wide.count(t) ? wide_subscribe : own_subscribe).insert(t);
    rules = AllowRule(own_publish, own_subscribe, topics.PartitionOf(""));
    if (!wide_publish.empty() || !wide_subscribe.empty()) rules += AllowRule(wide_publish, wide_subscribe, kRunPartitions);
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- satsim permissions of '" + Escape(topics.role) + "' (" + Escape(topics.description) +
         "); written by `satsim security init` from the scenario's declared ports. -->\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\"\n"
         "     xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
         "    <grant name=\"satsim_" + Escape(topics.role) + "\">\n"
         "      <subject_name>" + Escape(subject_name) + "</subject_name>\n"
         "      <validity><not_before>" + not_before + "</not_before><not_after>" + not_after + "</not_after></validity>\n" +
         rules +
         "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
}

RoleTopics ReadPermissionsTopics(const std::string& xml) {
  RoleTopics t;
  if (xml.find("<grant ") == std::string::npos) throw SecurityError("permissions document: no <grant>");
  std::set<std::string> in_run_partitions;
  const std::string spacecraft_prefix = std::string(kRunPartitions) + "/sc";
  std::string rule, section, partition;
  size_t rule_end = 0, end = 0;
  for (size_t r = 0; Between(xml, "allow_rule", r, &rule_end, &rule) != std::string::npos; r = rule_end) {
    for (const char* kind : {"publish", "subscribe"}) {
      if (Between(rule, kind, 0, &end, &section) == std::string::npos) continue;
      if (Between(section, "partition", 0, &end, &partition) == std::string::npos) {
        throw SecurityError(std::string("permissions document: a <") + kind + "> without a <partition>");
      }
      partition = Unescape(partition);
      const std::set<std::string> topics = ReadTopics(section);
      (std::string(kind) == "publish" ? t.publish : t.subscribe).insert(topics.begin(), topics.end());
      if (partition == kRunPartitions) {
        in_run_partitions.insert(topics.begin(), topics.end());
      } else if (partition.rfind(spacecraft_prefix, 0) == 0) {
        const std::string id = partition.substr(spacecraft_prefix.size());
        if (id.empty() || id.size() > 5 || id.find_first_not_of("0123456789") != std::string::npos ||
            std::stoul(id) == 0 || std::stoul(id) > 65535 || (t.spacecraft != 0 && t.spacecraft != std::stoul(id))) {
          throw SecurityError("permissions document: partition '" + partition + "' is not one satsim writes");
        }
        t.spacecraft = static_cast<uint16_t>(std::stoul(id));
      } else {
        throw SecurityError("permissions document: partition '" + partition + "' is not one satsim writes");
      }
    }
  }
  if (t.spacecraft != 0) t.run_wide = in_run_partitions;
  return t;
}

}  // namespace satsim::security
