// One participant's identity folder (docs/security.md), as `satsim security init` writes it: self-contained,
// so that a container or another host needs this folder only.
//   identity_ca.pem     the identity CA's certificate (verifies every participant's certificate)
//   permissions_ca.pem  the permissions CA's certificate (verifies the governance and permissions)
//   governance.p7s      the domain's governance, signed by the permissions CA
//   cert.pem, key.pem   this identity's certificate and its private key (mode 0600)
//   permissions.p7s     this identity's permissions, signed by the permissions CA
//   permissions.xml     the same, unsigned, for people (not read by DDS)
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace satsim::security {

struct IdentityFiles {
  explicit IdentityFiles(const std::string& dir);
  std::string dir, identity_ca, permissions_ca, governance, certificate, private_key, permissions, permissions_text;
};

struct Identity {
  std::string dir;
  std::string subject;   // "CN=fsw,O=satsim"
  std::string role;      // the common name: "fsw"
  std::string permissions_xml;   // the permissions document, as verified from permissions.p7s
  // The participant properties that select Fast DDS's builtin plugins with these files (dds.sec.*).
  std::vector<std::pair<std::string, std::string>> properties;
};

// Checks every file of the folder before DDS sees it, and throws SecurityError naming the first file that
// is missing, unreadable, readable by others (the key), malformed, not signed by its CA, expired, or (the
// permissions) for another subject. What Fast DDS would refuse with a log line, this names.
Identity LoadIdentity(const std::string& dir);

}  // namespace satsim::security
