// DDS Security's files (services/security, docs/security.md), checked against OpenSSL's own command-line
// tool as the independent verifier: the certificates verify with `openssl verify`, the signed documents
// with `openssl smime -verify`, the keys are P-256; a changed byte, another CA, a foreign key are refused.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "satsim/security/documents.h"
#include "satsim/security/identity.h"
#include "satsim/security/init.h"
#include "satsim/security/pki.h"

using namespace satsim::security;
namespace fs = std::filesystem;

namespace {

std::string Dir(const std::string& name) {
  const std::string d = fs::temp_directory_path().string() + "/satsim_security_test_" + name + "_" + std::to_string(getpid());
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void Write(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

// `command` through the shell: its exit code and output.
int Shell(const std::string& command, std::string* output = nullptr) {
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return -1;
  std::string out;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out.append(buf, n);
  const int st = pclose(p);
  if (output) *output = out;
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

unsigned Mode(const std::string& path) {
  struct stat st {};
  stat(path.c_str(), &st);
  return st.st_mode & 0777;
}

RoleTopics Role(const std::string& name, std::set<std::string> publish, std::set<std::string> subscribe) {
  RoleTopics r;
  r.role = name;
  r.description = "test role " + name;
  r.publish = std::move(publish);
  r.subscribe = std::move(subscribe);
  return r;
}

}  // namespace

TEST(Pki, CertificatesAreP256EcdsaAndVerifyWithOpenSslsOwnTool) {
  const std::string d = Dir("pki");
  const KeyPair ca = MakeCertificateAuthority("test CA", 30);
  const KeyPair id = MakeIdentity(ca, "fsw", 10);
  Write(d + "/ca.pem", ca.certificate);
  Write(d + "/id.pem", id.certificate);
  Write(d + "/id.key", id.private_key);
  std::string out;
  EXPECT_EQ(Shell("openssl verify -CAfile " + d + "/ca.pem " + d + "/id.pem", &out), 0) << out;
  ASSERT_EQ(Shell("openssl x509 -noout -text -in " + d + "/id.pem", &out), 0) << out;
  EXPECT_NE(out.find("prime256v1"), std::string::npos) << out;
  EXPECT_NE(out.find("ecdsa-with-SHA256"), std::string::npos) << out;
  EXPECT_NE(out.find("CA:FALSE"), std::string::npos) << out;
  ASSERT_EQ(Shell("openssl x509 -noout -text -in " + d + "/ca.pem", &out), 0) << out;
  EXPECT_NE(out.find("CA:TRUE"), std::string::npos) << out;
  ASSERT_EQ(Shell("openssl pkey -noout -text -in " + d + "/id.key", &out), 0) << out;
  EXPECT_NE(out.find("P-256"), std::string::npos) << out;
  EXPECT_EQ(SubjectName(id.certificate), "CN=fsw,O=satsim");
  // The validity the permissions document copies: 10 days from now.
  ASSERT_EQ(Shell("openssl x509 -noout -enddate -dateopt iso_8601 -in " + d + "/id.pem", &out), 0) << out;
  EXPECT_NE(out.find(NotAfter(id.certificate).substr(0, 10)), std::string::npos) << out << " vs " << NotAfter(id.certificate);
  EXPECT_LT(NotBefore(id.certificate), NotAfter(id.certificate));
  EXPECT_NO_THROW(VerifyCertificate(id.certificate, ca.certificate));
  EXPECT_NO_THROW(VerifyKeyMatches(id.certificate, id.private_key));
}

TEST(Pki, AnotherCasCertificateAndAForeignKeyAreRefused) {
  const KeyPair ca = MakeCertificateAuthority("test CA", 30);
  const KeyPair other = MakeCertificateAuthority("other CA", 30);
  const KeyPair id = MakeIdentity(ca, "fsw", 10);
  const KeyPair intruder = MakeIdentity(other, "fsw", 10);
  EXPECT_THROW(VerifyCertificate(intruder.certificate, ca.certificate), SecurityError);
  EXPECT_THROW(VerifyKeyMatches(id.certificate, intruder.private_key), SecurityError);
  EXPECT_THROW(VerifyCertificate("not a certificate", ca.certificate), SecurityError);
}

TEST(Pki, SignedDocumentsVerifyWithOpenSslAndAChangedByteIsRefused) {
  const std::string d = Dir("smime");
  const KeyPair ca = MakeCertificateAuthority("permissions CA", 30);
  const std::string text = GovernanceXml();
  const std::string signed_text = SignSmime(text, ca);
  Write(d + "/ca.pem", ca.certificate);
  Write(d + "/g.p7s", signed_text);
  std::string out;
  // What Fast DDS's plugin does with the file, by OpenSSL's tool.
  ASSERT_EQ(Shell("openssl smime -verify -text -in " + d + "/g.p7s -CAfile " + d + "/ca.pem -out " + d + "/g.out", &out), 0) << out;
  std::string verified = Read(d + "/g.out");
  verified.erase(std::remove(verified.begin(), verified.end(), '\r'), verified.end());   // (S/MIME text: CRLF)
  EXPECT_EQ(verified, text);
  std::string content = VerifySmime(signed_text, ca.certificate);
  content.erase(std::remove(content.begin(), content.end(), '\r'), content.end());
  EXPECT_EQ(content, text);
  // One byte of the signed content changed (a DENY made ALLOW, say): refused by both.
  std::string tampered = signed_text;
  const size_t at = tampered.find("ENCRYPT");
  ASSERT_NE(at, std::string::npos);
  tampered[at] = 'X';
  Write(d + "/t.p7s", tampered);
  EXPECT_NE(Shell("openssl smime -verify -text -in " + d + "/t.p7s -CAfile " + d + "/ca.pem -out /dev/null", &out), 0);
  EXPECT_THROW(VerifySmime(tampered, ca.certificate), SecurityError);
  // Signed by another CA: refused.
  EXPECT_THROW(VerifySmime(SignSmime(text, MakeCertificateAuthority("other", 30)), ca.certificate), SecurityError);
}

TEST(Documents, GovernanceEncryptsTheCommandPathAndSignsTheRest) {
  const std::string g = GovernanceXml();
  EXPECT_NE(g.find("<allow_unauthenticated_participants>false</allow_unauthenticated_participants>"), std::string::npos);
  EXPECT_NE(g.find("<discovery_protection_kind>ENCRYPT</discovery_protection_kind>"), std::string::npos);
  EXPECT_NE(g.find("<liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>"), std::string::npos);
  // The command topics' rules come before the catch-all (the first matching rule applies).
  const size_t tc = g.find("<topic_expression>satsim/tc</topic_expression>");
  const size_t all = g.find("<topic_expression>*</topic_expression>");
  ASSERT_NE(tc, std::string::npos);
  ASSERT_NE(all, std::string::npos);
  EXPECT_LT(tc, all);
  EXPECT_NE(g.find("<data_protection_kind>ENCRYPT</data_protection_kind>", tc), std::string::npos);
  EXPECT_EQ(g.find("<metadata_protection_kind>NONE</metadata_protection_kind>"),
            g.find("<metadata_protection_kind>NONE</metadata_protection_kind>", all));   // (only in the catch-all)
  // Every other topic: signed by the whole-message signature, which covers every submessage.
  EXPECT_NE(g.find("<rtps_protection_kind>SIGN</rtps_protection_kind>"), std::string::npos);
}

TEST(Documents, PermissionsListExactlyTheRolesTopicsAndDenyTheRest) {
  const RoleTopics r = Role("fsw", {"satsim/dev/mtb/cmd", "satsim/tc/ack"}, {"satsim/tc", "satsim/dev/magnetometer/meas"});
  const std::string xml = PermissionsXml(r, "CN=fsw,O=satsim", "2026-01-01T00:00:00", "2031-01-01T00:00:00");
  EXPECT_NE(xml.find("<subject_name>CN=fsw,O=satsim</subject_name>"), std::string::npos);
  EXPECT_NE(xml.find("<default>DENY</default>"), std::string::npos);
  const RoleTopics back = ReadPermissionsTopics(xml);
  EXPECT_EQ(back.publish, r.publish);
  EXPECT_EQ(back.subscribe, r.subscribe);
  // A role that may use no topic (the discovery server) may still join the domains, and nothing more.
  const std::string none = PermissionsXml(Role("nobody", {}, {}), "CN=nobody,O=satsim", "2026-01-01T00:00:00", "2031-01-01T00:00:00");
  EXPECT_NE(none.find("<allow_rule>"), std::string::npos);
  EXPECT_EQ(none.find("<publish>"), std::string::npos);
  EXPECT_EQ(none.find("<subscribe>"), std::string::npos);
  EXPECT_TRUE(ReadPermissionsTopics(none).publish.empty());
  EXPECT_THROW(ReadPermissionsTopics("<dds/>"), SecurityError);
}

// A fleet spacecraft's process: its topics in its spacecraft's partition, its tap in the run's; each topic in one
// rule (Fast DDS decides by the first rule listing it).
TEST(Documents, AFleetSpacecraftsPermissionsAllowItsTopicsInItsPartitionOnly) {
  RoleTopics r = Role("sat3_fsw", {"satsim/tc/ack", "satsim/record/tap/sat3_fsw"}, {"satsim/tc", "satsim/clock/step_begin"});
  r.spacecraft = 3;
  r.run_wide = {"satsim/record/tap/sat3_fsw", "satsim/clock/step_begin"};
  const std::string xml = PermissionsXml(r, "CN=sat3_fsw,O=satsim", "2026-01-01T00:00:00", "2031-01-01T00:00:00");
  const size_t own = xml.find("<partition>satsim.run.*/sc3</partition>"), wide = xml.find("<partition>satsim.run.*</partition>");
  ASSERT_NE(own, std::string::npos) << xml;
  ASSERT_NE(wide, std::string::npos) << xml;
  const size_t second_rule = xml.find("<allow_rule>", xml.find("<allow_rule>") + 1);
  ASSERT_NE(second_rule, std::string::npos);
  EXPECT_LT(own, second_rule);
  EXPECT_GT(wide, second_rule);
  const size_t ack = xml.find("<topic>satsim/tc/ack</topic>"), tap = xml.find("<topic>satsim/record/tap/sat3_fsw</topic>");
  ASSERT_NE(ack, std::string::npos);
  ASSERT_NE(tap, std::string::npos);
  EXPECT_LT(ack, second_rule);
  EXPECT_GT(tap, second_rule);
  const RoleTopics back = ReadPermissionsTopics(xml);
  EXPECT_EQ(back.publish, r.publish);
  EXPECT_EQ(back.subscribe, r.subscribe);
  EXPECT_EQ(back.spacecraft, 3);
  EXPECT_EQ(back.run_wide, r.run_wide);
  EXPECT_EQ(back.PartitionOf("satsim/tc/ack"), "satsim.run.*/sc3");
  // What covers what: a run-wide grant covers sc3's use, sc3's does not cover sc5's nor a shared process's.
  RoleTopics sat5 = r, shared = Role("fsw", {"satsim/tc/ack"}, {});
  sat5.spacecraft = 5;
  EXPECT_TRUE(shared.Covers(r, "satsim/tc/ack"));
  EXPECT_TRUE(back.Covers(r, "satsim/tc/ack"));
  EXPECT_FALSE(back.Covers(sat5, "satsim/tc/ack"));
  EXPECT_FALSE(back.Covers(shared, "satsim/tc/ack"));
  EXPECT_TRUE(back.Covers(sat5, "satsim/clock/step_begin"));
  // A partition satsim never writes is refused on reading.
  std::string odd = xml;
  odd.replace(odd.find("satsim.run.*/sc3"), 16, "satsim.run.*/scX");
  EXPECT_THROW(ReadPermissionsTopics(odd), SecurityError);
}

TEST(InitDir, MakesSelfContainedIdentitiesWithPrivateKeysAndKeepsThemWhenRunAgain) {
  const std::string d = Dir("init");
  const InitReport first = InitSecurityDir(d, {Role("plant", {"satsim/plant/truth"}, {}), Role("observer", {}, {"satsim/plant/truth"})});
  EXPECT_GT(first.created, 10);
  EXPECT_EQ(Mode(d + "/ca"), 0700u);
  EXPECT_EQ(Mode(d + "/ca/identity_ca.key"), 0600u);
  EXPECT_EQ(Mode(d + "/ca/permissions_ca.key"), 0600u);
  for (const std::string role : {"plant", "observer"}) {
    EXPECT_EQ(Mode(d + "/" + role + "/key.pem"), 0600u) << role;
    const Identity id = LoadIdentity(d + "/" + role);
    EXPECT_EQ(id.subject, "CN=" + role + ",O=satsim");
    EXPECT_EQ(id.role, role);
    EXPECT_FALSE(fs::exists(d + "/" + role + "/identity_ca.key"));   // (no CA key in an identity folder)
    std::string out;
    EXPECT_EQ(Shell("openssl smime -verify -text -in " + d + "/" + role + "/permissions.p7s -CAfile " + d + "/" + role +
                    "/permissions_ca.pem -out /dev/null", &out), 0) << out;
  }
  const std::string ca = Read(d + "/ca/identity_ca.pem"), plant_cert = Read(d + "/plant/cert.pem");
  const std::string plant_perm = Read(d + "/plant/permissions.p7s");
  // Again, with one more role and one more topic for the plant: the CAs and the certificates stay; the
  // plant's permissions are re-signed with the union; the new role is added.
  const InitReport second = InitSecurityDir(d, {Role("plant", {"satsim/plant/environment"}, {}), Role("fsw", {"satsim/tc/ack"}, {})});
  EXPECT_EQ(Read(d + "/ca/identity_ca.pem"), ca);
  EXPECT_EQ(Read(d + "/plant/cert.pem"), plant_cert);
  EXPECT_NE(Read(d + "/plant/permissions.p7s"), plant_perm);
  const RoleTopics plant = ReadPermissionsTopics(LoadIdentity(d + "/plant").permissions_xml);
  EXPECT_EQ(plant.publish, (std::set<std::string>{"satsim/plant/environment", "satsim/plant/truth"}));
  EXPECT_EQ(LoadIdentity(d + "/fsw").subject, "CN=fsw,O=satsim");
  EXPECT_TRUE(fs::exists(d + "/observer/cert.pem"));   // (kept: roles.yaml remembers it)
  EXPECT_EQ(ReadRoles(d).size(), 3u);
  // A third time with nothing new: nothing changes.
  const InitReport third = InitSecurityDir(d, {Role("fsw", {"satsim/tc/ack"}, {})});
  EXPECT_EQ(third.created, 0);
  EXPECT_EQ(third.updated, 0);
  EXPECT_THROW(InitSecurityDir(d, {Role("../x", {}, {})}), SecurityError);
  EXPECT_THROW(InitSecurityDir(d, {Role("ca", {}, {})}), SecurityError);
}

TEST(InitDir, AHalfCertificateAuthorityIsNotReplaced) {
  const std::string d = Dir("half_ca");
  InitSecurityDir(d, {Role("plant", {}, {})});
  fs::remove(d + "/ca/permissions_ca.key");
  try {
    InitSecurityDir(d, {Role("plant", {}, {})});
    FAIL() << "a CA without its key was replaced";
  } catch (const SecurityError& e) {
    EXPECT_NE(std::string(e.what()).find("permissions_ca has a certificate but no key"), std::string::npos) << e.what();
  }
}

TEST(LoadIdentity, NamesTheFileThatIsMissingTamperedForeignOrReadableByOthers) {
  const std::string d = Dir("load");
  InitSecurityDir(d, {Role("fsw", {"satsim/tc/ack"}, {"satsim/tc"}), Role("plant", {}, {})});
  const std::string fsw = d + "/fsw";
  const auto expect_refused = [](const std::string& dir, const std::string& file, const std::string& why) {
    try {
      LoadIdentity(dir);
      ADD_FAILURE() << "accepted " << dir << " (" << why << ")";
    } catch (const SecurityError& e) {
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << why << ": " << e.what();
    }
  };
  ASSERT_NO_THROW(LoadIdentity(fsw));
  // One byte of the signed permissions changed.
  const std::string perm = Read(fsw + "/permissions.p7s");
  std::string tampered = perm;
  tampered[tampered.find("satsim/tc/ack")] = 'S';
  Write(fsw + "/permissions.p7s", tampered);
  expect_refused(fsw, fsw + "/permissions.p7s", "tampered permissions");
  // Another identity's (valid, signed) permissions: not for this subject.
  Write(fsw + "/permissions.p7s", Read(d + "/plant/permissions.p7s"));
  expect_refused(fsw, fsw + "/permissions.p7s", "the plant's permissions");
  Write(fsw + "/permissions.p7s", perm);
  // Another identity's key.
  const std::string key = Read(fsw + "/key.pem");
  Write(fsw + "/key.pem", Read(d + "/plant/key.pem"));
  expect_refused(fsw, fsw + "/key.pem", "the plant's key");
  Write(fsw + "/key.pem", key);
  // The key readable by everyone.
  chmod((fsw + "/key.pem").c_str(), 0644);
  expect_refused(fsw, fsw + "/key.pem", "mode 0644");
  chmod((fsw + "/key.pem").c_str(), 0600);
  // A certificate of another CA.
  const std::string other = Dir("load_other");
  InitSecurityDir(other, {Role("fsw", {}, {})});
  const std::string cert = Read(fsw + "/cert.pem");
  Write(fsw + "/cert.pem", Read(other + "/fsw/cert.pem"));
  expect_refused(fsw, fsw + "/cert.pem", "another CA's certificate");
  Write(fsw + "/cert.pem", cert);
  // A missing governance.
  fs::remove(fsw + "/governance.p7s");
  expect_refused(fsw, fsw + "/governance.p7s", "no governance");
  expect_refused(d + "/nobody", d + "/nobody", "no folder");
}
