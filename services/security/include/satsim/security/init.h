// `satsim security init DIR`: the folder of a secured run (docs/security.md).
//   DIR/ca/            the two certificate authorities (identity, permissions) with their keys (0600, folder 0700)
//   DIR/governance.xml the governance document, and governance.p7s signed by the permissions CA
//   DIR/roles.yaml     what each identity may write and read: the union over every scenario init was given
//   DIR/<role>/        one identity folder per role (identity.h), self-contained
// Re-running keeps the CAs, every identity whose certificate still verifies, and every permissions document
// that still says the same; it adds the roles that are missing and re-signs what changed.
#pragma once

#include <string>
#include <vector>

#include "satsim/security/documents.h"

namespace satsim::security {

struct InitReport {
  std::vector<std::string> lines;   // one per file made, updated or kept, for people
  int created = 0, updated = 0, kept = 0;
};

// Throws SecurityError (a half CA, a role name that is not a plain file name) or runtime::IoError (a write).
InitReport InitSecurityDir(const std::string& dir, const std::vector<RoleTopics>& roles);

// The roles DIR/roles.yaml holds (what earlier inits granted); empty if there is none.
std::vector<RoleTopics> ReadRoles(const std::string& dir);

inline constexpr int kCaValidityDays = 3653;        // ten years
inline constexpr int kIdentityValidityDays = 1826;  // five years (docs/security.md: rotating them)

}  // namespace satsim::security
