#pragma once
// How a client makes sure it talks to the right server, and says who it is: the CA that
// signed the server's certificate (and a client certificate for mutual TLS), and a bearer
// token. Read from files once, when the program starts. Free of gRPC headers.
#include <string>

#include "mhg/tls/pem.h"

namespace mhg::net {

// The flags every client takes (see security_flags.h), as given.
struct SecurityFlags {
  std::string tlsCa, tlsCert, tlsKey;
  std::string tlsServerName;  // the name to check the server's certificate against, if not its address's host
  std::string tokenFile;
};

struct ClientSecurity {
  tls::ClientFiles tls;    // caPem empty: plain text
  std::string serverName;  // empty: the address's host
  std::string token;       // sent as "authorization: Bearer TOKEN" on every call; empty: none
  bool usesTls() const { return !tls.caPem.empty(); }
};

// The environment variable a token may come from when no --token-file is given.
inline constexpr const char* kTokenVariable = "MHG_TOKEN";

// Reads the files (and $MHG_TOKEN without a token file); throws std::invalid_argument
// naming the file and its problem. A token never comes from the command line, where any
// user's `ps` would show it.
ClientSecurity loadClientSecurity(const SecurityFlags& flags);

// The token in `file`: its first line without surrounding blanks. Throws naming the file
// when it cannot be read or the line is empty.
std::string readTokenFile(const std::string& file);

}  // namespace mhg::net
