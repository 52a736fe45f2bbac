#include "mhg/auth/auth_file.h"

#include <cctype>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mhg/tls/digest.h"

namespace mhg::auth {
namespace {

constexpr size_t kMaxFileBytes = 1 << 20;

bool validName(std::string_view n) {
  if (n.empty() || n.size() > 64) return false;
  for (const char c : n)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '@' || c == '-')) return false;
  return true;
}

bool validHash(std::string_view h) {
  if (h.size() != 64) return false;
  for (const char c : h)
    if (!std::isxdigit(static_cast<unsigned char>(c))) return false;
  return true;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

void checkName(std::string_view name) {
  if (!validName(name)) throw std::invalid_argument("bad name '" + std::string(name) + "' (1-64 of letters, digits and ._@-)");
}

const char* roleName(Role role) {
  switch (role) {
    case Role::Viewer: return "viewer";
    case Role::Editor: return "editor";
    case Role::Admin: return "admin";
  }
  return "?";
}

bool parseRole(std::string_view name, Role* role) {
  for (const Role r : {Role::Viewer, Role::Editor, Role::Admin})
    if (name == roleName(r)) {
      *role = r;
      return true;
    }
  return false;
}

AuthTable AuthTable::parse(std::string_view text, const std::string& where) {
  AuthTable table;
  std::unordered_map<std::string, int> names;  // name -> line
  std::istringstream in{std::string(text)};
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const auto fail = [&](const std::string& problem) {
      throw std::invalid_argument(where + ":" + std::to_string(number) + ": " + problem);
    };
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream fields(line);
    std::string name, role, digest, extra;
    if (!(fields >> name)) continue;
    if (!(fields >> role >> digest)) fail("expected NAME ROLE SHA256");
    if (fields >> extra) fail("unexpected '" + extra + "' after the hash");
    try {
      checkName(name);
    } catch (const std::invalid_argument& e) {
      fail(e.what());
    }
    Principal p{name, Role::Viewer};
    if (!parseRole(role, &p.role)) fail("unknown role '" + role + "' (viewer, editor or admin)");
    if (!validHash(digest)) fail("the hash of '" + name + "' is not 64 hex digits (a SHA-256)");
    if (const auto seen = names.find(name); seen != names.end())
      fail("'" + name + "' is named again (first on line " + std::to_string(seen->second) + ")");
    names.emplace(name, number);
    if (!table.byHash_.emplace(lower(digest), std::move(p)).second) fail("this hash is granted twice");
  }
  return table;
}

AuthTable AuthTable::read(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::invalid_argument(file + ": cannot read the auth file");
  std::string text(kMaxFileBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<size_t>(in.gcount()));
  if (text.size() > kMaxFileBytes) throw std::invalid_argument(file + ": the auth file is larger than 1 MiB");
  return parse(text, file);
}

const Principal* AuthTable::find(std::string_view token) const {
  const auto it = byHash_.find(tls::sha256Hex(token));
  return it == byHash_.end() ? nullptr : &it->second;
}

const Principal* AuthTable::named(const std::string& name) const {
  for (const auto& [hash, p] : byHash_)
    if (p.name == name) return &p;
  return nullptr;
}

std::vector<Principal> AuthTable::principals() const {
  std::vector<Principal> out;
  for (const auto& [hash, p] : byHash_) out.push_back(p);
  return out;
}

std::string authLine(const std::string& name, Role role, std::string_view token) {
  return name + " " + roleName(role) + " " + tls::sha256Hex(token);
}

bool validToken(std::string_view token, std::string* why) {
  if (token.empty()) return *why = "the token is empty", false;
  if (token.size() > 4096) return *why = "the token is longer than 4096 characters", false;
  for (const char c : token)
    if (c <= ' ' || c > '~') return *why = "the token has a blank or non-ASCII character", false;
  return true;
}

}  // namespace mhg::auth
