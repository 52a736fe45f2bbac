#include "mhg/net/security.h"

#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "mhg/auth/auth_file.h"

namespace mhg::net {
namespace {

std::string trimmed(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t\r\n");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r\n") - a + 1);
}

void checkToken(const std::string& token, const std::string& where) {
  std::string why;
  if (!auth::validToken(token, &why)) throw std::invalid_argument(where + ": " + why);
}

}  // namespace

std::string readTokenFile(const std::string& file) {
  std::ifstream in(file);
  if (!in) throw std::invalid_argument(file + ": cannot read the token file");
  std::string line;
  std::getline(in, line);
  line = trimmed(line);
  checkToken(line, file);
  return line;
}

ClientSecurity loadClientSecurity(const SecurityFlags& flags) {
  ClientSecurity s;
  s.tls = tls::loadClientFiles(flags.tlsCa, flags.tlsCert, flags.tlsKey);
  if (!flags.tlsServerName.empty() && !s.usesTls())
    throw std::invalid_argument("--tls-server-name " + flags.tlsServerName + " needs --tls-ca");
  s.serverName = flags.tlsServerName;
  if (!flags.tokenFile.empty()) {
    s.token = readTokenFile(flags.tokenFile);
  } else if (const char* env = std::getenv(kTokenVariable); env && *env) {
    s.token = trimmed(env);
    checkToken(s.token, std::string("$") + kTokenVariable);
  }
  return s;
}

}  // namespace mhg::net
