#include "launcher/security_setup.h"

#include <cstdio>
#include <stdexcept>

#include "satsim/nodes/security_roles.h"
#include "satsim/security/identity.h"
#include "satsim/security/init.h"
#include "satsim/security/pki.h"

namespace satsim::launcher {
namespace {

// The topics of `wanted` that `allowed` does not list, or lists in a narrower partition than `needed` uses them
// (a grant for one spacecraft of a fleet given to a process of another, or to a shared one).
std::string Missing(const std::set<std::string>& wanted, const std::set<std::string>& allowed,
                    const security::RoleTopics& needed, const security::RoleTopics& grant) {
  std::string out;
  int n = 0;
  for (const auto& t : wanted) {
    if (allowed.count(t) && grant.Covers(needed, t)) continue;
    const std::string what = allowed.count(t) ? t + " in partition " + needed.PartitionOf(t) + " (it allows " +
                                                    grant.PartitionOf(t) + ")"
                                              : t;
    if (n++ < 3) out += (out.empty() ? "" : ", ") + what;
  }
  if (n > 3) out += " and " + std::to_string(n - 3) + " more";
  return out;
}

}  // namespace

int SecurityInit(const std::string& dir, const std::vector<std::string>& scenario_paths) {
  std::vector<security::RoleTopics> roles;
  for (const auto& path : scenario_paths) {
    runtime::Scenario sc;
    try {
      sc = runtime::LoadScenario(path);
      for (auto& r : nodes::SecurityRoles(sc)) roles.push_back(std::move(r));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "satsim security init: invalid scenario: %s\n", e.what());
      return 2;
    }
  }
  try {
    const security::InitReport report = security::InitSecurityDir(dir, roles);
    for (const auto& line : report.lines) {
      if (line.rfind("kept", 0) != 0) std::printf("  %s\n", line.c_str());
    }
    std::printf("security init %s: %d files created, %d updated, %d kept (%zu roles; docs/security.md)\n", dir.c_str(),
                report.created, report.updated, report.kept, security::ReadRoles(dir).size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "satsim security init: %s\n", e.what());
    return 1;
  }
}

std::map<std::string, std::string> CheckSecurityDir(const runtime::Scenario& sc, const std::string& dir, bool record,
                                                    bool discovery_server, bool console) {
  if (discovery_server) {
    // Fast DDS 2.9 gives an authenticated participant a GUID prefix derived from its certificate, so a
    // secured discovery server is not at the well-known prefix its clients are given, and they never find it.
    throw std::runtime_error("security: a secured run discovers peer to peer only (dds.discovery: peers, not server): "
                             "Fast DDS 2.9 moves an authenticated discovery server's GUID prefix away from the one its "
                             "clients are configured with (docs/security.md)");
  }
  std::map<std::string, std::string> subjects;
  for (const auto& role : nodes::SecurityRoles(sc)) {
    const bool process = role.role != "recorder" && role.role != "operator" && role.role != "observer" &&
                         role.role != "console";
    if (!process && !(record && role.role == "recorder") && !(console && role.role == "console")) continue;
    security::Identity id;
    try {
      id = security::LoadIdentity(dir + "/" + role.role);
    } catch (const security::SecurityError& e) {
      throw std::runtime_error(std::string("security: ") + e.what() + " (the identity of " +
                               (process ? "process '" + role.role + "'" : "the " + role.role) +
                               "; `satsim security init " + dir + " --scenario " + sc.file + "` makes what is missing)");
    }
    const security::RoleTopics allowed = security::ReadPermissionsTopics(id.permissions_xml);
    const std::string no_write = Missing(role.publish, allowed.publish, role, allowed),
                      no_read = Missing(role.subscribe, allowed.subscribe, role, allowed);
    if (!no_write.empty() || !no_read.empty()) {
      throw std::runtime_error("security: " + id.dir + "/permissions.p7s does not let '" + role.role + "' " +
                               (no_write.empty() ? "" : "write " + no_write) +
                               (!no_write.empty() && !no_read.empty() ? " nor " : "") +
                               (no_read.empty() ? "" : "read " + no_read) + ", which the scenario " + sc.file +
                               " declares: `satsim security init " + dir + " --scenario " + sc.file + "` adds them");
    }
    subjects[role.role] = id.subject;
  }
  return subjects;
}

}  // namespace satsim::launcher
