#pragma once
// The connection-security flags, one definition for every client's command line.
#include <CLI/CLI.hpp>

#include "mhg/net/security.h"

namespace mhg::net {

inline void addSecurityFlags(CLI::App& app, SecurityFlags* f) {
  const char* group = "Security";
  app.add_option("--tls-ca", f->tlsCa, "PEM file of the CA that signed the server's certificate: connect with TLS")
      ->group(group);
  app.add_option("--tls-cert", f->tlsCert, "PEM client certificate, for a server that asks for one (mutual TLS)")
      ->group(group);
  app.add_option("--tls-key", f->tlsKey, "PEM private key of --tls-cert")->group(group);
  app.add_option("--tls-server-name", f->tlsServerName,
                 "name the server's certificate must carry, when it is not the --server host")
      ->group(group);
  app.add_option("--token-file", f->tokenFile,
                 std::string("file whose first line is this client's access token (else $") + kTokenVariable + ")")
      ->group(group);
}

}  // namespace mhg::net
