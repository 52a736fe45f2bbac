// The auth file: what it grants, what it refuses by line, and that it holds no token.
#include <gtest/gtest.h>

#include <fstream>
#include <set>

#include "../support/temp_dir.h"
#include "mhg/auth/auth_file.h"
#include "mhg/tls/digest.h"

namespace mhg::auth {
namespace {

TEST(Digest, Sha256IsTheStandardOne) {
  EXPECT_EQ(tls::sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(tls::sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Digest, TokensAreLongRandomAndHeaderSafe) {
  std::set<std::string> seen;
  for (int i = 0; i < 100; ++i) {
    const std::string t = tls::randomToken();
    EXPECT_EQ(t.size(), 43u);
    std::string why;
    EXPECT_TRUE(validToken(t, &why)) << why;
    EXPECT_EQ(t.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"), std::string::npos);
    seen.insert(t);
  }
  EXPECT_EQ(seen.size(), 100u);
}

TEST(AuthFile, GrantsEachTokenItsHoldersRole) {
  const std::string text = "# team\n" + authLine("vera", Role::Viewer, "t-vera") + "\n\n" +
                           authLine("ed", Role::Editor, "t-ed") + "  # the editor\n" +
                           authLine("ada@lab", Role::Admin, "t-ada") + "\n";
  EXPECT_EQ(text.find("t-ed"), std::string::npos) << "the file holds hashes, not tokens";
  const AuthTable t = AuthTable::parse(text, "auth");
  EXPECT_EQ(t.size(), 3u);
  ASSERT_NE(t.find("t-ed"), nullptr);
  EXPECT_EQ(t.find("t-ed")->name, "ed");
  EXPECT_EQ(t.find("t-ed")->role, Role::Editor);
  EXPECT_EQ(t.find("t-ada")->role, Role::Admin);
  EXPECT_EQ(t.find("t-vera "), nullptr);
  EXPECT_EQ(t.find("T-ED"), nullptr);
  EXPECT_EQ(t.named("vera")->role, Role::Viewer);
}

TEST(AuthFile, BadLinesAreRefusedByLine) {
  const std::string h = std::string(64, 'a'), g = std::string(64, 'b');
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"vera viewer\n", "auth:1: expected NAME ROLE SHA256"},
      {"\nvera boss " + h + "\n", "auth:2: unknown role 'boss' (viewer, editor or admin)"},
      {"vera viewer 1234\n", "auth:1: the hash of 'vera' is not 64 hex digits (a SHA-256)"},
      {"vera viewer " + h + " extra\n", "auth:1: unexpected 'extra' after the hash"},
      {"v/era viewer " + h + "\n", "auth:1: bad name 'v/era' (1-64 of letters, digits and ._@-)"},
      {"vera viewer " + h + "\nvera editor " + g + "\n", "auth:2: 'vera' is named again (first on line 1)"},
      {"vera viewer " + h + "\ned editor " + h + "\n", "auth:2: this hash is granted twice"},
  };
  for (const auto& [text, message] : cases) {
    try {
      AuthTable::parse(text, "auth");
      ADD_FAILURE() << "accepted: " << text;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), message);
    }
  }
  test::TempDir dir;
  EXPECT_THROW(AuthTable::read(dir.file("none")), std::invalid_argument);
  std::ofstream(dir.file("big")) << std::string((1 << 20) + 1, '#');
  EXPECT_THROW(AuthTable::read(dir.file("big")), std::invalid_argument);
}

}  // namespace
}  // namespace mhg::auth
