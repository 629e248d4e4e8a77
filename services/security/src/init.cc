#include "satsim/security/init.h"

#include <sys/stat.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "satsim/runtime/files.h"
#include "satsim/security/identity.h"
#include "satsim/security/pki.h"

namespace satsim::security {
namespace {

namespace fs = std::filesystem;

bool Exists(const std::string& p) { return fs::exists(p); }

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SecurityError(path + ": unreadable");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void MakeDir(const std::string& d, unsigned mode) {
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec || ::chmod(d.c_str(), static_cast<mode_t>(mode)) != 0) throw runtime::IoError(ec ? ec.value() : errno, d);
}

void CheckRoleName(const std::string& role) {
  bool ok = !role.empty() && role.size() <= 64 && role != "ca" && role[0] != '.';
  for (char c : role) ok = ok && (std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.');
  if (!ok) throw SecurityError("role '" + role + "' cannot be an identity folder (letters, digits, _ - . only; not 'ca')");
}

class Init {
 public:
  explicit Init(const std::string& dir) : dir_(fs::absolute(dir).lexically_normal().string()) {}

  // A file written only if its content changes; says which.
  void Put(const std::string& path, const std::string& content, unsigned mode = 0644) {
    if (Exists(path) && Read(path) == content) return;
    const bool existed = Exists(path);
    runtime::WriteFileAtomically(path, content, true, mode);
    Say(existed ? "updated" : "created", path);
  }

  void Say(const std::string& what, const std::string& path) {
    report_.lines.push_back(what + " " + path);
    (what == "created" ? report_.created : what == "updated" ? report_.updated : report_.kept)++;
  }

  KeyPair Authority(const std::string& name, const std::string& common_name) {
    const std::string cert = dir_ + "/ca/" + name + ".pem", key = dir_ + "/ca/" + name + ".key";
    if (Exists(cert) != Exists(key)) {
      throw SecurityError(dir_ + "/ca: " + name + " has " + (Exists(cert) ? "a certificate but no key" : "a key but no certificate") +
                          ": restore it or move the folder away (its identities would all have to be made again)");
    }
    if (Exists(cert)) {
      KeyPair ca{Read(cert), Read(key)};
      try {
        VerifyKeyMatches(ca.certificate, ca.private_key);
        VerifyCertificate(ca.certificate, ca.certificate);
      } catch (const SecurityError& e) {
        throw SecurityError(cert + ": " + e.what());
      }
      Say("kept", cert);
      return ca;
    }
    KeyPair ca = MakeCertificateAuthority(common_name, kCaValidityDays);
    Put(key, ca.private_key, 0600);
    Put(cert, ca.certificate);
    return ca;
  }

  void Run(const std::vector<RoleTopics>& given) {
    MakeDir(dir_, 0755);
    MakeDir(dir_ + "/ca", 0700);
    const KeyPair identity_ca = Authority("identity_ca", "satsim identity CA");
    const KeyPair permissions_ca = Authority("permissions_ca", "satsim permissions CA");
    const std::string governance = GovernanceXml();
    Put(dir_ + "/governance.xml", governance);
    const std::string governance_signed = Signed(dir_ + "/governance.p7s", governance, permissions_ca);
    // The roles: what earlier inits granted, with this scenario's added.
    std::map<std::string, RoleTopics> roles;
    for (auto& r : ReadRoles(dir_)) roles[r.role] = r;
    for (const auto& r : given) {
      CheckRoleName(r.role);
      const bool known = roles.count(r.role) > 0;
      RoleTopics& into = roles[r.role];
      into.role = r.role;
      // A role one scenario gives to a fleet spacecraft's process and another to a shared one (or another
      // spacecraft's) keeps the wider grant: every partition of the run.
      if (!known) into.spacecraft = r.spacecraft;
      else if (into.spacecraft != r.spacecraft) into.spacecraft = 0;
      into.run_wide.insert(r.run_wide.begin(), r.run_wide.end());
      if (into.description.empty() || into.description.find(r.description) == std::string::npos) {
        into.description = into.description.empty() ? r.description : into.description + "; " + r.description;
      }
      into.publish.insert(r.publish.begin(), r.publish.end());
      into.subscribe.insert(r.subscribe.begin(), r.subscribe.end());
    }
    for (const auto& [name, role] : roles) {
      const std::string d = dir_ + "/" + name;
      MakeDir(d, 0755);
      const IdentityFiles f(d);
      Put(f.identity_ca, identity_ca.certificate);
      Put(f.permissions_ca, permissions_ca.certificate);
      Put(f.governance, governance_signed);
      std::string cert;
      if (Exists(f.certificate) && Exists(f.private_key)) {
        try {
          cert = Read(f.certificate);
          VerifyCertificate(cert, identity_ca.certificate);
          VerifyKeyMatches(cert, Read(f.private_key));
          if (SubjectName(cert) != "CN=" + name + ",O=satsim") throw SecurityError("another subject");
          Say("kept", f.certificate);
        } catch (const SecurityError&) {
          cert.clear();   // (another CA's, expired, or a key that is not its own: made again)
        }
      }
      if (cert.empty()) {
        const KeyPair id = MakeIdentity(identity_ca, name, kIdentityValidityDays);
        runtime::WriteFileAtomically(f.private_key, id.private_key, true, 0600);
        Say("created", f.private_key);
        Put(f.certificate, id.certificate);
        cert = id.certificate;
      }
      const std::string xml = PermissionsXml(role, SubjectName(cert), NotBefore(cert), NotAfter(cert));
      Put(f.permissions_text, xml);
      Signed(f.permissions, xml, permissions_ca);
    }
    WriteRoles(roles);
  }

  InitReport report() const { return report_; }

 private:
  // The signed form of `text` at `path`: kept if it still verifies and says `text`, else signed again.
  std::string Signed(const std::string& path, const std::string& text, const KeyPair& ca) {
    if (Exists(path)) {
      const std::string old = Read(path);
      try {
        if (Canonical(VerifySmime(old, ca.certificate)) == Canonical(text)) {
          Say("kept", path);
          return old;
        }
      } catch (const SecurityError&) {
      }
    }
    const std::string s = SignSmime(text, ca);
    Put(path, s);
    return s;
  }

  // (S/MIME text mode turns line ends into CRLF.)
  static std::string Canonical(std::string s) {
    std::string out;
    for (char c : s) if (c != '\r') out += c;
    return out;
  }

  void WriteRoles(const std::map<std::string, RoleTopics>& roles) {
    YAML::Emitter y;
    y << YAML::Comment("satsim security init: what each identity may write (publish) and read (subscribe); the union "
                       "over every scenario given. The signed permissions documents are what DDS enforces; this file "
                       "only tells `satsim run --security` whether a scenario fits.");
    y << YAML::BeginMap << YAML::Key << "roles" << YAML::Value << YAML::BeginMap;
    for (const auto& [name, r] : roles) {
      y << YAML::Key << name << YAML::Value << YAML::BeginMap;
      y << YAML::Key << "description" << YAML::Value << r.description;
      y << YAML::Key << "publish" << YAML::Value << YAML::BeginSeq;
      for (const auto& t : r.publish) y << t;
      y << YAML::EndSeq << YAML::Key << "subscribe" << YAML::Value << YAML::BeginSeq;
      for (const auto& t : r.subscribe) y << t;
      y << YAML::EndSeq;
      if (r.spacecraft != 0) {
        y << YAML::Key << "spacecraft" << YAML::Value << r.spacecraft;
        y << YAML::Key << "run_wide" << YAML::Value << YAML::BeginSeq;
        for (const auto& t : r.run_wide) y << t;
        y << YAML::EndSeq;
      }
      y << YAML::EndMap;
    }
    y << YAML::EndMap << YAML::EndMap;
    Put(dir_ + "/roles.yaml", std::string(y.c_str()) + "\n");
  }

  std::string dir_;
  InitReport report_;
};

}  // namespace

std::vector<RoleTopics> ReadRoles(const std::string& dir) {
  const std::string path = dir + "/roles.yaml";
  if (!Exists(path)) return {};
  std::vector<RoleTopics> out;
  try {
    const YAML::Node top = YAML::LoadFile(path);
    for (const auto& kv : top["roles"]) {
      RoleTopics r;
      r.role = kv.first.as<std::string>();
      r.description = kv.second["description"].as<std::string>("");
      for (const auto& t : kv.second["publish"]) r.publish.insert(t.as<std::string>());
      for (const auto& t : kv.second["subscribe"]) r.subscribe.insert(t.as<std::string>());
      r.spacecraft = kv.second["spacecraft"].as<uint16_t>(0);
      for (const auto& t : kv.second["run_wide"]) r.run_wide.insert(t.as<std::string>());
      out.push_back(std::move(r));
    }
  } catch (const YAML::Exception& e) {
    throw SecurityError(path + ": " + e.what() + " (written by satsim security init; remove it to start the roles afresh)");
  }
  return out;
}

InitReport InitSecurityDir(const std::string& dir, const std::vector<RoleTopics>& roles) {
  Init init(dir);
  init.Run(roles);
  return init.report();
}

}  // namespace satsim::security
