#include "mhg/tls/pem.h"

#include <openssl/bio.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace mhg::tls {
namespace {

// Every OpenSSL object gets an owner.
struct FreeBio { void operator()(BIO* b) const { BIO_free(b); } };
struct FreeX509 { void operator()(X509* x) const { X509_free(x); } };
struct FreeKey { void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); } };
using Bio = std::unique_ptr<BIO, FreeBio>;
using Cert = std::unique_ptr<X509, FreeX509>;
using Key = std::unique_ptr<EVP_PKEY, FreeKey>;

constexpr size_t kMaxPemBytes = 1 << 20;

[[noreturn]] void fail(const std::string& file, const std::string& problem) {
  throw std::invalid_argument(file + ": " + problem);
}

std::string readFile(const std::string& file, const char* what) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, std::string("cannot read the ") + what);
  std::ostringstream s;
  s << in.rdbuf();
  std::string text = s.str();
  if (text.size() > kMaxPemBytes) fail(file, std::string("the ") + what + " is larger than 1 MiB; not a PEM file");
  return text;
}

Bio memory(const std::string& text) { return Bio(BIO_new_mem_buf(text.data(), static_cast<int>(text.size()))); }

std::vector<Cert> certificates(const std::string& pem) {
  std::vector<Cert> out;
  Bio bio = memory(pem);
  while (X509* x = PEM_read_bio_X509(bio.get(), nullptr, nullptr, nullptr)) out.emplace_back(x);
  ERR_clear_error();  // the end of the file reads as an error
  return out;
}

std::string day(const ASN1_TIME* t) {
  struct tm tm {};
  if (!ASN1_TIME_to_tm(t, &tm)) return "?";
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

std::string subject(X509* x) {
  char buf[256];
  X509_NAME_oneline(X509_get_subject_name(x), buf, sizeof buf);
  return buf;
}

// Certificates of `file`, each within its validity period.
std::string checkedCertificates(const std::string& file, const char* what) {
  std::string pem = readFile(file, what);
  const std::vector<Cert> certs = certificates(pem);
  if (certs.empty()) fail(file, std::string("no PEM certificate in the ") + what + " (expected -----BEGIN CERTIFICATE-----)");
  for (const Cert& c : certs) {
    if (X509_cmp_current_time(X509_get0_notAfter(c.get())) < 0)
      fail(file, "certificate " + subject(c.get()) + " expired on " + day(X509_get0_notAfter(c.get())));
    if (X509_cmp_current_time(X509_get0_notBefore(c.get())) > 0)
      fail(file, "certificate " + subject(c.get()) + " is not valid before " + day(X509_get0_notBefore(c.get())));
  }
  return pem;
}

Identity checkedIdentity(const std::string& certFile, const std::string& keyFile, const char* role) {
  Identity id;
  if (certFile.empty() && keyFile.empty()) return id;
  if (keyFile.empty()) fail(certFile, std::string("the ") + role + " certificate needs its private key (--tls-key)");
  if (certFile.empty()) fail(keyFile, std::string("the ") + role + " private key needs its certificate (--tls-cert)");
  id.certPem = checkedCertificates(certFile, (std::string(role) + " certificate").c_str());
  id.keyPem = readFile(keyFile, "private key");
  Bio bio = memory(id.keyPem);
  Key key(PEM_read_bio_PrivateKey(bio.get(), nullptr, nullptr, nullptr));
  ERR_clear_error();
  if (!key) fail(keyFile, "no unencrypted PEM private key (expected -----BEGIN PRIVATE KEY-----)");
  const std::vector<Cert> certs = certificates(id.certPem);
  if (X509_check_private_key(certs.front().get(), key.get()) != 1) {
    ERR_clear_error();
    fail(keyFile, "this private key does not belong to the certificate in " + certFile + " (" +
                      subject(certs.front().get()) + ")");
  }
  return id;
}

}  // namespace

ServerFiles loadServerFiles(const std::string& certFile, const std::string& keyFile, const std::string& clientCaFile) {
  ServerFiles f;
  if (certFile.empty() && keyFile.empty()) {
    if (!clientCaFile.empty()) fail(clientCaFile, "a client CA needs the server's own certificate (--tls-cert, --tls-key)");
    return f;
  }
  f.identity = checkedIdentity(certFile, keyFile, "server");
  if (!clientCaFile.empty()) f.clientCaPem = checkedCertificates(clientCaFile, "client CA");
  return f;
}

ClientFiles loadClientFiles(const std::string& caFile, const std::string& certFile, const std::string& keyFile) {
  ClientFiles f;
  if (caFile.empty() && !(certFile.empty() && keyFile.empty()))
    fail(certFile.empty() ? keyFile : certFile, "a client certificate needs the server's CA (--tls-ca)");
  if (caFile.empty()) return f;
  f.caPem = checkedCertificates(caFile, "CA");
  f.identity = checkedIdentity(certFile, keyFile, "client");
  return f;
}

std::string describe(const std::string& pem) {
  const std::vector<Cert> certs = certificates(pem);
  if (certs.empty()) return "no certificate";
  return subject(certs.front().get()) + ", expires " + day(X509_get0_notAfter(certs.front().get()));
}

}  // namespace mhg::tls
