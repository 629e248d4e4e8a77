// The DDS Security documents of a satsim run (docs/security.md): one governance document for the domain,
// one permissions document per identity. Plain XML text here; pki.h signs them.
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

namespace satsim::security {

// What one identity may do: the topics it may write and read. Derived from the scenario's declared ports
// (nodes::SecurityRoles), never written by hand.
struct RoleTopics {
  std::string role;                  // the identity's folder and common name: a process, "recorder", "operator", ...
  std::string description;           // for people ("process fsw: nodes fsw")
  std::set<std::string> publish;     // exact topic names
  std::set<std::string> subscribe;
  // A fleet spacecraft's process (every node of it belongs to spacecraft `spacecraft`, and it is not the clock's):
  // its topics are allowed only in that spacecraft's partition, "satsim.run.*/sc<id>", except `run_wide` (its
  // recording tap, the clock's step_begin), which its shared endpoints use in the run's own partition.
  // 0: every partition of a run.
  uint16_t spacecraft = 0;
  std::set<std::string> run_wide;

  // The partition expression under which `topic` is allowed.
  std::string PartitionOf(const std::string& topic) const;
  // Whether this grant allows `topic` wherever `needed` needs it (the same partition, or every one of the run).
  bool Covers(const RoleTopics& needed, const std::string& topic) const;
};

// The topics whose payload and submessages are encrypted (the rest are signed): telecommands, their
// acknowledgements and the ground uplink.
const std::vector<std::string>& EncryptedTopics();

// The governance document: every participant authenticated, discovery and liveliness encrypted, every
// RTPS message signed, read and write access control on every topic, EncryptedTopics() encrypted
// (submessages and payload) on top (docs/security.md says why the rest is signed per message).
std::string GovernanceXml();

// The permissions document of one identity: the grant for `subject_name` (RFC 2253, as in its
// certificate) valid [not_before, not_after], allowing exactly `topics`, denying everything else.
std::string PermissionsXml(const RoleTopics& topics, const std::string& subject_name, const std::string& not_before,
                           const std::string& not_after);

// The topics a permissions document allows (its <publish> and <subscribe> lists, with their partitions), read
// back from the text PermissionsXml writes; throws SecurityError on text it did not write.
RoleTopics ReadPermissionsTopics(const std::string& xml);

}  // namespace satsim::security
