#pragma once
// Hashes and random secrets, from OpenSSL.
#include <string>
#include <string_view>

namespace mhg::tls {

// SHA-256 of `data`, as 64 lower-case hex digits.
std::string sha256Hex(std::string_view data);

// A new secret from the system's random source: `bytes` bytes as unpadded base64url
// (32 bytes: 43 characters). Throws std::runtime_error when no randomness is available.
std::string randomToken(size_t bytes = 32);

}  // namespace mhg::tls
