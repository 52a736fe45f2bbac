#pragma once
// Test certificates made with openssl at run time (EC P-256, a few milliseconds each): a CA,
// a server certificate for 127.0.0.1 and localhost, a client certificate, and the wrong
// ones a test needs (another CA and its client, an expired server certificate).
#include <stdexcept>
#include <string>

#include "server_process.h"
#include "temp_dir.h"

namespace mhg::test {

struct Certificates {
  std::string ca, serverCert, serverKey, clientCert, clientKey;
  std::string otherCa, otherClientCert, otherClientKey;  // a CA that signed nothing of the server's
  std::string expiredCert, expiredKey;                   // signed by `ca`, expired yesterday
};

inline Certificates makeCertificates(const TempDir& dir) {
  const std::string d = dir.file("");
  const std::string script = R"(set -e
cd ")" + d + R"("
key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }
ca() { key "$1.key"; openssl req -x509 -new -key "$1.key" -out "$1.pem" -days 2 -subj "/CN=$1" 2>/dev/null; }
leaf() {  # name CN ca days extension
  key "$1.key"
  openssl req -new -key "$1.key" -out "$1.csr" -subj "/CN=$2" 2>/dev/null
  printf '%s\n' "$5" > "$1.ext"
  openssl x509 -req -in "$1.csr" -CA "$3.pem" -CAkey "$3.key" -CAcreateserial -days "$4" -extfile "$1.ext" \
    -out "$1.pem" 2>/dev/null
}
ca test-ca
ca other-ca
leaf server localhost test-ca 2 "subjectAltName=IP:127.0.0.1,DNS:localhost"
leaf expired localhost test-ca -1 "subjectAltName=IP:127.0.0.1,DNS:localhost"
leaf client mhg-test-client test-ca 2 "extendedKeyUsage=clientAuth"
leaf other-client mhg-other-client other-ca 2 "extendedKeyUsage=clientAuth"
)";
  const ProcessResult r = run({"/bin/sh", "-c", script}, 60);
  if (r.exitCode != 0) throw std::runtime_error("openssl could not make the test certificates: " + r.err);
  Certificates c;
  c.ca = d + "test-ca.pem";
  c.serverCert = d + "server.pem";
  c.serverKey = d + "server.key";
  c.clientCert = d + "client.pem";
  c.clientKey = d + "client.key";
  c.otherCa = d + "other-ca.pem";
  c.otherClientCert = d + "other-client.pem";
  c.otherClientKey = d + "other-client.key";
  c.expiredCert = d + "expired.pem";
  c.expiredKey = d + "expired.key";
  return c;
}

}  // namespace mhg::test
