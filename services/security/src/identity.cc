#include "satsim/security/identity.h"

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "satsim/security/pki.h"

namespace satsim::security {
namespace {

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SecurityError(path + ": missing or unreadable");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw SecurityError(path + ": unreadable");
  return s.str();
}

template <typename F>
void Check(const std::string& path, F&& f) {
  try {
    f();
  } catch (const SecurityError& e) {
    throw SecurityError(path + ": " + e.what());
  }
}

}  // namespace

IdentityFiles::IdentityFiles(const std::string& d)
    : dir(std::filesystem::absolute(d).lexically_normal().string()),
      identity_ca(dir + "/identity_ca.pem"),
      permissions_ca(dir + "/permissions_ca.pem"),
      governance(dir + "/governance.p7s"),
      certificate(dir + "/cert.pem"),
      private_key(dir + "/key.pem"),
      permissions(dir + "/permissions.p7s"),
      permissions_text(dir + "/permissions.xml") {}

Identity LoadIdentity(const std::string& dir) {
  const IdentityFiles f(dir);
  if (!std::filesystem::is_directory(f.dir)) throw SecurityError(f.dir + ": no such identity folder");
  const std::string identity_ca = Read(f.identity_ca), permissions_ca = Read(f.permissions_ca);
  const std::string cert = Read(f.certificate), key = Read(f.private_key);
  const std::string governance = Read(f.governance), permissions = Read(f.permissions);
  struct stat st {};
  if (::stat(f.private_key.c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw SecurityError(f.private_key + ": the private key is readable by others (mode " + mode + "; chmod 600 it)");
  }
  Identity id;
  id.dir = f.dir;
  Check(f.certificate, [&] { VerifyCertificate(cert, identity_ca); });
  Check(f.private_key, [&] { VerifyKeyMatches(cert, key); });
  Check(f.governance, [&] { VerifySmime(governance, permissions_ca); });
  std::string granted;
  Check(f.permissions, [&] { granted = VerifySmime(permissions, permissions_ca); });
  id.subject = SubjectName(cert);
  if (granted.find("<subject_name>" + id.subject + "</subject_name>") == std::string::npos) {
    throw SecurityError(f.permissions + ": grants nothing to " + id.subject + ", the subject of " + f.certificate);
  }
  id.permissions_xml = granted;
  const size_t cn = id.subject.find("CN=");
  id.role = cn == std::string::npos ? id.subject : id.subject.substr(cn + 3, id.subject.find(',', cn) - cn - 3);
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.", access = "dds.sec.access.builtin.Access-Permissions.";
  id.properties = {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", "file://" + f.identity_ca},
      {auth + "identity_certificate", "file://" + f.certificate},
      {auth + "private_key", "file://" + f.private_key},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", "file://" + f.permissions_ca},
      {access + "governance", "file://" + f.governance},
      {access + "permissions", "file://" + f.permissions},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  return id;
}

}  // namespace satsim::security
