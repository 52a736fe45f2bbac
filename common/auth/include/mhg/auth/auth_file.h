#pragma once
// Who may do what: the tokens of an --auth file, each with its holder's name and role.
// A token is kept only as its SHA-256; the file holds no secret a reader could use.
//
// The file, one token per line (blank lines and # comments aside):
//   NAME ROLE SHA256
// NAME: 1-64 of [A-Za-z0-9._@-], unique; ROLE: viewer, editor or admin; SHA256: 64 hex digits
// of the token's SHA-256, unique.
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace mhg::auth {

// Each role may do what the one before it may, and more.
enum class Role { Viewer = 0, Editor = 1, Admin = 2 };
const char* roleName(Role role);
// False for a name that is not a role.
bool parseRole(std::string_view name, Role* role);

struct Principal {
  std::string name;
  Role role = Role::Viewer;
};

class AuthTable {
 public:
  // Parses an auth file's text; `where` names it in errors. Throws std::invalid_argument
  // "WHERE:LINE: problem".
  static AuthTable parse(std::string_view text, const std::string& where);
  // Reads and parses `file` (at most 1 MiB).
  static AuthTable read(const std::string& file);

  // The holder of `token`, or null when no line has its hash.
  const Principal* find(std::string_view token) const;
  // The holder named `name`, or null.
  const Principal* named(const std::string& name) const;
  size_t size() const { return byHash_.size(); }
  std::vector<Principal> principals() const;

 private:
  std::unordered_map<std::string, Principal> byHash_;
};

// The line that grants `token` to `name` as `role`.
std::string authLine(const std::string& name, Role role, std::string_view token);

// A holder's name: 1-64 of [A-Za-z0-9._@-]. Throws std::invalid_argument saying so otherwise.
void checkName(std::string_view name);

// A token's text: what a client may send in an HTTP/2 header (printable ASCII, no blanks,
// 1-4096 characters). False with the reason otherwise.
bool validToken(std::string_view token, std::string* why);

}  // namespace mhg::auth
