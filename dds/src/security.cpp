#include "exo/dds/security.hpp"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>

#include "exo/dds/participant.hpp"

namespace exo::dds {
namespace {

namespace fs = std::filesystem;

std::optional<Security>& process_security_storage() {
  static std::optional<Security> s;
  return s;
}

struct Free {
  void operator()(X509* p) const { X509_free(p); }
  void operator()(EVP_PKEY* p) const { EVP_PKEY_free(p); }
  void operator()(BIO* p) const { BIO_free(p); }
  void operator()(PKCS7* p) const { PKCS7_free(p); }
  void operator()(X509_STORE* p) const { X509_STORE_free(p); }
  void operator()(X509_STORE_CTX* p) const { X509_STORE_CTX_free(p); }
};
template <class T>
using Owned = std::unique_ptr<T, Free>;

std::string openssl_error() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return std::string(": ") + buf;
}

[[noreturn]] void bad(const fs::path& file, const std::string& why) {
  throw DdsError("DDS-Security: " + file.string() + ": " + why +
                 " (scripts/keystore.sh -k KEYSTORE check lists every problem)");
}

Owned<BIO> open_file(const fs::path& file) {
  if (!fs::is_regular_file(file)) bad(file, "missing");
  Owned<BIO> b(BIO_new_file(file.c_str(), "r"));
  if (!b) bad(file, "cannot be read");
  return b;
}

Owned<X509> read_cert(const fs::path& file) {
  Owned<BIO> b = open_file(file);
  Owned<X509> c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) bad(file, "not a PEM certificate" + openssl_error());
  if (X509_cmp_current_time(X509_get0_notAfter(c.get())) < 0) bad(file, "expired");
  if (X509_cmp_current_time(X509_get0_notBefore(c.get())) > 0) bad(file, "not valid yet");
  return c;
}

bool issued_by(X509* cert, X509* ca) {
  Owned<X509_STORE> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca);
  Owned<X509_STORE_CTX> ctx(X509_STORE_CTX_new());
  X509_STORE_CTX_init(ctx.get(), store.get(), cert, nullptr);
  const bool ok = X509_verify_cert(ctx.get()) == 1;
  ERR_clear_error();
  return ok;
}

std::string rfc2253(X509* cert) {
  Owned<BIO> out(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(out.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

// The content of a document signed by the permissions CA as Fast DDS 2.9.1 verifies it
// (SMIME_read_PKCS7, PKCS7_verify with PKCS7_TEXT).
std::string verified_content(const fs::path& file, X509* permissions_ca) {
  Owned<BIO> in = open_file(file);
  BIO* detached = nullptr;
  Owned<PKCS7> p7(SMIME_read_PKCS7(in.get(), &detached));
  Owned<BIO> content(detached);
  if (!p7) bad(file, "not an S/MIME signed document" + openssl_error());
  Owned<X509_STORE> store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), permissions_ca);
  Owned<BIO> out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content.get(), out.get(), PKCS7_TEXT) != 1)
    bad(file,
        "not signed by ca/permissions_ca.cert.pem with 'openssl smime -sign -text' (as Fast DDS "
        "verifies it)" +
            openssl_error());
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

fs::path absolute(const std::string& keystore) {
  std::error_code ec;
  const fs::path p = fs::absolute(keystore, ec);
  return ec ? fs::path(keystore) : p.lexically_normal();
}

}  // namespace

std::optional<std::string> resolve_keystore(const std::optional<std::string>& option) {
  if (option) return option;
  const char* env = std::getenv("EXO_DDS_KEYSTORE");
  if (env != nullptr && *env != '\0') return std::string(env);
  return std::nullopt;
}

void set_process_security(std::optional<Security> security) {
  process_security_storage() = std::move(security);
}

const std::optional<Security>& process_security() { return process_security_storage(); }

void check_keystore(const Security& s) {
  const fs::path k = absolute(s.keystore);
  if (!fs::is_directory(k)) bad(k, "not a folder (scripts/keystore.sh -k DIR init makes one)");
  const fs::path e = k / "enclaves" / s.enclave;
  if (!fs::is_directory(e))
    bad(e, "no identity '" + s.enclave + "' in this keystore (scripts/keystore.sh -k " +
               k.string() + " add " + s.enclave + ")");
  const Owned<X509> id_ca = read_cert(k / "ca/identity_ca.cert.pem");
  const Owned<X509> perm_ca = read_cert(k / "ca/permissions_ca.cert.pem");
  if (EVP_PKEY_eq(X509_get0_pubkey(id_ca.get()), X509_get0_pubkey(perm_ca.get())) == 1)
    bad(k / "ca/permissions_ca.cert.pem",
        "the same key as the identity CA: with one CA for both, Fast DDS 2.9.1 accepts "
        "permissions a participant signed itself");
  const Owned<X509> cert = read_cert(e / "cert.pem");
  if (!issued_by(cert.get(), id_ca.get()))
    bad(e / "cert.pem", "not issued by ca/identity_ca.cert.pem");
  if (issued_by(cert.get(), perm_ca.get()))
    bad(e / "cert.pem",
        "issued by the permissions CA, which must sign nothing but the governance and the "
        "permissions");
  {
    Owned<BIO> b = open_file(e / "key.pem");
    Owned<EVP_PKEY> key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
    if (!key) bad(e / "key.pem", "not an unencrypted PEM private key" + openssl_error());
    if (X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      bad(e / "key.pem", "not the key of cert.pem");
    }
  }
  (void)verified_content(k / "governance.p7s", perm_ca.get());
  const std::string permissions = verified_content(e / "permissions.p7s", perm_ca.get());
  const auto a = permissions.find("<subject_name>");
  const auto b = permissions.find("</subject_name>");
  const std::string subject = rfc2253(cert.get());
  if (a == std::string::npos || b == std::string::npos || b < a)
    bad(e / "permissions.p7s", "no <subject_name> in its grant");
  const std::string grant = permissions.substr(a + 14, b - a - 14);
  if (grant != subject)
    bad(e / "permissions.p7s",
        "its grant names '" + grant + "', the certificate is '" + subject + "' (RFC 2253 order)");
}

std::vector<std::pair<std::string, std::string>> security_properties(const Security& s) {
  const fs::path k = absolute(s.keystore);
  const fs::path e = k / "enclaves" / s.enclave;
  const auto uri = [](const fs::path& p) { return "file://" + p.string(); };
  const std::string pki = "dds.sec.auth.builtin.PKI-DH.";
  const std::string ac = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {pki + "identity_ca", uri(k / "ca/identity_ca.cert.pem")},
      {pki + "identity_certificate", uri(e / "cert.pem")},
      {pki + "private_key", uri(e / "key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {ac + "permissions_ca", uri(k / "ca/permissions_ca.cert.pem")},
      {ac + "governance", uri(k / "governance.p7s")},
      {ac + "permissions", uri(e / "permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

}  // namespace exo::dds
