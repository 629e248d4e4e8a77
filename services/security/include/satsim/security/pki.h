// The public-key pieces of DDS Security (docs/security.md), on OpenSSL's libcrypto: ECDSA P-256 keys,
// X.509 certificates (certificate authorities and identities), S/MIME signatures of the governance and
// permissions documents. No DDS here: dds_bus.cc hands the files to Fast DDS's plugins, and
// identity.h checks them first so that a broken file is named before Fast DDS refuses it silently.
#pragma once

#include <stdexcept>
#include <string>

namespace satsim::security {

// A file or document that is missing, malformed or does not verify; the message names it and says why.
class SecurityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A certificate and its private key, both PEM. The key is a secret: never logged, never recorded.
struct KeyPair {
  std::string certificate;
  std::string private_key;
};

// A new ECDSA P-256 key and a self-signed CA certificate "CN=<common_name>,O=satsim", valid `days`
// from now, signed ECDSA-SHA256 (the only signature the Fast DDS plugins accept besides RSASSA-PSS).
KeyPair MakeCertificateAuthority(const std::string& common_name, int days);

// A new ECDSA P-256 key and its certificate "CN=<common_name>,O=satsim", signed by `ca`, valid `days`.
KeyPair MakeIdentity(const KeyPair& ca, const std::string& common_name, int days);

// A certificate's subject in RFC 2253 form ("CN=plant,O=satsim"), as the permissions document names it.
std::string SubjectName(const std::string& certificate_pem);

// A certificate's validity as the permissions document writes it (UTC, "2026-12-17T18:00:00").
std::string NotBefore(const std::string& certificate_pem);
std::string NotAfter(const std::string& certificate_pem);

// `text` clear-signed by `signer` (S/MIME multipart/signed, detached, text mode: what
// `openssl smime -sign -text` writes and Fast DDS's Access-Permissions plugin reads).
std::string SignSmime(const std::string& text, const KeyPair& signer);

// The content of an S/MIME document that verifies against the CA certificate `ca_pem`; throws
// SecurityError (with OpenSSL's reason) if it does not.
std::string VerifySmime(const std::string& smime, const std::string& ca_pem);

// Throws SecurityError unless `certificate_pem` is signed by `ca_pem` and valid now.
void VerifyCertificate(const std::string& certificate_pem, const std::string& ca_pem);

// Throws SecurityError unless `private_key_pem` is the key of `certificate_pem`.
void VerifyKeyMatches(const std::string& certificate_pem, const std::string& private_key_pem);

}  // namespace satsim::security
