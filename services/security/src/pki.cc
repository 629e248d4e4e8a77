#include "satsim/security/pki.h"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/rand.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#include <ctime>
#include <memory>

namespace satsim::security {
namespace {

template <typename T, void (*F)(T*)>
struct Deleter {
  void operator()(T* p) const { F(p); }
};
void FreeBio(BIO* b) { BIO_free_all(b); }
using Bio = std::unique_ptr<BIO, Deleter<BIO, FreeBio>>;
using Key = std::unique_ptr<EVP_PKEY, Deleter<EVP_PKEY, EVP_PKEY_free>>;
using Cert = std::unique_ptr<X509, Deleter<X509, X509_free>>;
using Store = std::unique_ptr<X509_STORE, Deleter<X509_STORE, X509_STORE_free>>;
using StoreCtx = std::unique_ptr<X509_STORE_CTX, Deleter<X509_STORE_CTX, X509_STORE_CTX_free>>;
using Pkcs7 = std::unique_ptr<PKCS7, Deleter<PKCS7, PKCS7_free>>;
using Extension = std::unique_ptr<X509_EXTENSION, Deleter<X509_EXTENSION, X509_EXTENSION_free>>;

// OpenSSL's reason for the last failure ("... : no start line"), and the error queue emptied.
std::string Reason() {
  std::string text;
  while (const unsigned long e = ERR_get_error()) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    text = buf;   // (the first is the deepest; the last says what was being done)
  }
  return text.empty() ? "no OpenSSL reason" : text;
}

[[noreturn]] void Fail(const std::string& what) { throw SecurityError(what + " (" + Reason() + ")"); }

Bio MemoryIn(const std::string& text) {
  Bio b(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  if (!b) Fail("cannot allocate a memory BIO");
  return b;
}

Bio MemoryOut() {
  Bio b(BIO_new(BIO_s_mem()));
  if (!b) Fail("cannot allocate a memory BIO");
  return b;
}

std::string Contents(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return n > 0 ? std::string(data, static_cast<size_t>(n)) : std::string();
}

Cert ReadCertificate(const std::string& pem, const char* what) {
  Bio in = MemoryIn(pem);
  Cert c(PEM_read_bio_X509(in.get(), nullptr, nullptr, nullptr));
  if (!c) Fail(std::string("not a PEM certificate: ") + what);
  return c;
}

Key ReadKey(const std::string& pem) {
  Bio in = MemoryIn(pem);
  Key k(PEM_read_bio_PrivateKey(in.get(), nullptr, nullptr, nullptr));
  if (!k) Fail("not a PEM private key");
  return k;
}

Key NewP256Key() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) Fail("cannot generate an ECDSA P-256 key");
  return k;
}

void AddExtension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  Extension ext(X509V3_EXT_conf_nid(nullptr, &ctx, nid, value));
  if (!ext || !X509_add_ext(cert, ext.get(), -1)) Fail(std::string("cannot add the extension ") + value);
}

// A certificate for `key` named "CN=<cn>,O=satsim", issued by `issuer` (itself when null) with `issuer_key`.
Cert NewCertificate(EVP_PKEY* key, const std::string& cn, X509* issuer, EVP_PKEY* issuer_key, int days, bool ca) {
  Cert c(X509_new());
  if (!c) Fail("cannot allocate a certificate");
  unsigned char serial[16];
  if (RAND_bytes(serial, sizeof serial) != 1) Fail("no random serial number");
  serial[0] &= 0x7f;   // (positive)
  std::unique_ptr<BIGNUM, Deleter<BIGNUM, BN_free>> bn(BN_bin2bn(serial, sizeof serial, nullptr));
  if (!X509_set_version(c.get(), 2) || !bn || !BN_to_ASN1_INTEGER(bn.get(), X509_get_serialNumber(c.get())) ||
      !X509_gmtime_adj(X509_getm_notBefore(c.get()), -60) ||
      !X509_time_adj_ex(X509_getm_notAfter(c.get()), days, 0, nullptr) || !X509_set_pubkey(c.get(), key)) {
    Fail("cannot fill in the certificate of " + cn);
  }
  X509_NAME* name = X509_get_subject_name(c.get());
  if (!X509_NAME_add_entry_by_txt(name, "O", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>("satsim"), -1, -1, 0) ||
      !X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8, reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0) ||
      !X509_set_issuer_name(c.get(), issuer ? X509_get_subject_name(issuer) : name)) {
    Fail("cannot name the certificate of " + cn);
  }
  X509* signer = issuer ? issuer : c.get();
  AddExtension(c.get(), signer, NID_basic_constraints, ca ? "critical,CA:TRUE" : "critical,CA:FALSE");
  AddExtension(c.get(), signer, NID_key_usage, ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "critical,digitalSignature,keyAgreement");
  AddExtension(c.get(), signer, NID_subject_key_identifier, "hash");
  if (issuer) AddExtension(c.get(), signer, NID_authority_key_identifier, "keyid:always");
  if (!X509_sign(c.get(), issuer_key, EVP_sha256())) Fail("cannot sign the certificate of " + cn);
  return c;
}

KeyPair Pem(X509* cert, EVP_PKEY* key) {
  Bio c = MemoryOut(), k = MemoryOut();
  if (!PEM_write_bio_X509(c.get(), cert) || !PEM_write_bio_PrivateKey(k.get(), key, nullptr, nullptr, 0, nullptr, nullptr)) {
    Fail("cannot write a certificate or key as PEM");
  }
  return {Contents(c.get()), Contents(k.get())};
}

std::string IsoTime(const ASN1_TIME* t) {
  std::tm tm{};
  if (!ASN1_TIME_to_tm(t, &tm)) Fail("unreadable certificate time");
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

Store StoreOf(const std::string& ca_pem) {
  Store store(X509_STORE_new());
  if (!store) Fail("cannot allocate a certificate store");
  Cert ca = ReadCertificate(ca_pem, "the CA certificate");
  if (!X509_STORE_add_cert(store.get(), ca.get())) Fail("cannot use the CA certificate");
  return store;
}

}  // namespace

KeyPair MakeCertificateAuthority(const std::string& common_name, int days) {
  Key key = NewP256Key();
  Cert cert = NewCertificate(key.get(), common_name, nullptr, key.get(), days, true);
  return Pem(cert.get(), key.get());
}

KeyPair MakeIdentity(const KeyPair& ca, const std::string& common_name, int days) {
  Cert ca_cert = ReadCertificate(ca.certificate, "the CA certificate");
  Key ca_key = ReadKey(ca.private_key);
  Key key = NewP256Key();
  Cert cert = NewCertificate(key.get(), common_name, ca_cert.get(), ca_key.get(), days, false);
  return Pem(cert.get(), key.get());
}

std::string SubjectName(const std::string& certificate_pem) {
  Cert c = ReadCertificate(certificate_pem, "the certificate");
  Bio out = MemoryOut();
  if (X509_NAME_print_ex(out.get(), X509_get_subject_name(c.get()), 0, XN_FLAG_RFC2253) < 0) Fail("unprintable subject");
  return Contents(out.get());
}

std::string NotBefore(const std::string& certificate_pem) {
  return IsoTime(X509_get0_notBefore(ReadCertificate(certificate_pem, "the certificate").get()));
}

std::string NotAfter(const std::string& certificate_pem) {
  return IsoTime(X509_get0_notAfter(ReadCertificate(certificate_pem, "the certificate").get()));
}

std::string SignSmime(const std::string& text, const KeyPair& signer) {
  Cert cert = ReadCertificate(signer.certificate, "the signer's certificate");
  Key key = ReadKey(signer.private_key);
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in = MemoryIn(text);
  Pkcs7 p7(PKCS7_sign(cert.get(), key.get(), nullptr, in.get(), flags));
  if (!p7) Fail("cannot sign the document");
  Bio out = MemoryOut();
  Bio again = MemoryIn(text);
  if (!SMIME_write_PKCS7(out.get(), p7.get(), again.get(), flags)) Fail("cannot write the S/MIME document");
  return Contents(out.get());
}

std::string VerifySmime(const std::string& smime, const std::string& ca_pem) {
  Store store = StoreOf(ca_pem);
  Bio in = MemoryIn(smime);
  BIO* detached = nullptr;
  Pkcs7 p7(SMIME_read_PKCS7(in.get(), &detached));
  Bio content(detached);
  if (!p7) Fail("not an S/MIME signed document");
  Bio out = MemoryOut();
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1) {
    Fail("its signature does not verify against the permissions CA");
  }
  return Contents(out.get());
}

void VerifyCertificate(const std::string& certificate_pem, const std::string& ca_pem) {
  Store store = StoreOf(ca_pem);
  Cert cert = ReadCertificate(certificate_pem, "the certificate");
  StoreCtx ctx(X509_STORE_CTX_new());
  if (!ctx || !X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr)) Fail("cannot set up a verification");
  if (X509_verify_cert(ctx.get()) != 1) {
    const int err = X509_STORE_CTX_get_error(ctx.get());
    ERR_clear_error();
    throw SecurityError(std::string("the certificate does not verify against the identity CA: ") +
                        X509_verify_cert_error_string(err));
  }
}

void VerifyKeyMatches(const std::string& certificate_pem, const std::string& private_key_pem) {
  Cert cert = ReadCertificate(certificate_pem, "the certificate");
  Key key = ReadKey(private_key_pem);
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    throw SecurityError("the private key is not the certificate's");
  }
}

}  // namespace satsim::security
