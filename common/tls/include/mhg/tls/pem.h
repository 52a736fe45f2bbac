#pragma once
// The PEM files of a TLS set-up, read and checked when a program starts (before it listens or
// connects), so that a wrong file is named with what is wrong with it rather than surfacing
// later as a failed handshake. Free of OpenSSL and gRPC headers.
#include <string>

namespace mhg::tls {

// A certificate (chain) and its private key, as PEM text.
struct Identity {
  std::string certPem;
  std::string keyPem;
  bool empty() const { return certPem.empty(); }
};

struct ServerFiles {
  Identity identity;
  std::string clientCaPem;  // empty: clients are not asked for certificates
};

struct ClientFiles {
  std::string caPem;  // roots that must have signed the server's certificate
  Identity identity;  // empty: no client certificate (server-only TLS)
};

// Each throws std::invalid_argument "FILE: problem" for a file that cannot be read, holds no
// PEM certificate (or key), a key that does not belong to its certificate, or a certificate
// that has expired or is not valid yet. A certificate needs its key and a key its certificate.
ServerFiles loadServerFiles(const std::string& certFile, const std::string& keyFile, const std::string& clientCaFile);
ClientFiles loadClientFiles(const std::string& caFile, const std::string& certFile, const std::string& keyFile);

// The subject of the first certificate in `pem` and the day it expires, for logs
// ("CN=mhg.example.org, expires 2027-12-16").
std::string describe(const std::string& pem);

}  // namespace mhg::tls
