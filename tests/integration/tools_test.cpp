// mhg-ctl and the Python example against a real mhg-server on loopback.
#include <gtest/gtest.h>

#include <algorithm>

#include <nlohmann/json.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../support/temp_dir.h"

#include "../support/server_process.h"

using nlohmann::json;

namespace {

class Tools : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_ = new mhg::test::ServerProcess({"--scene", "robot_arm", "--gaussians", "3000", "--sh-degree", "1",
                                            "--fit-steps", "300", "--cache", MHG_TEST_CACHE_DIR});
  }
  static void TearDownTestSuite() {
    EXPECT_EQ(server_->stop().exitCode, 0);
    delete server_;
  }

  static mhg::test::ProcessResult ctl(std::vector<std::string> args) {
    args.insert(args.begin(), {MHG_CTL_BIN, "--server", server_->address()});
    return mhg::test::run(args, 30);
  }
  static json ctlJson(const std::vector<std::string>& args) {
    const mhg::test::ProcessResult r = ctl(args);
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return json::parse(r.out);
  }
  static uint64_t version(const std::vector<std::string>& args) {
    std::vector<std::string> a = args;
    a.push_back("--json");
    return ctlJson(a).at("version").get<uint64_t>();
  }

  static mhg::test::ServerProcess* server_;
};
mhg::test::ServerProcess* Tools::server_ = nullptr;

}  // namespace

TEST_F(Tools, InfoNodesStateAndFrameHaveTheDesignedShape) {
  const json info = ctlJson({"info", "--json"});
  for (const char* k : {"gaussians", "nodes", "layers", "version", "time"}) EXPECT_TRUE(info.contains(k)) << k;
  EXPECT_EQ(info["gaussians"], 3000);
  EXPECT_EQ(info["nodes"], 7);

  const json nodes = ctlJson({"nodes", "--json"});
  ASSERT_EQ(nodes["nodes"].size(), 7u);
  EXPECT_EQ(nodes["nodes"][0]["parent"], -1);
  EXPECT_EQ(nodes["nodes"][0]["edge"], "root");
  EXPECT_EQ(nodes["nodes"][5]["edge"], "nc");
  for (const json& n : nodes["nodes"])
    for (const char* k : {"id", "parent", "layer", "edge", "name", "gaussians"}) EXPECT_TRUE(n.contains(k)) << k;

  // The same tree as a Graphviz graph: a box per node, an arrow per edge styled by its type.
  const mhg::test::ProcessResult dot = ctl({"nodes", "--dot"});
  ASSERT_EQ(dot.exitCode, 0) << dot.err;
  EXPECT_EQ(dot.out.rfind("digraph \"robot_arm\" {", 0), 0u) << dot.out;
  EXPECT_NE(dot.out.find("3000 Gaussians, 7 nodes, 6 layers"), std::string::npos) << dot.out;
  EXPECT_NE(dot.out.find("n4 -> n5 [label=\" nc\", style=bold]"), std::string::npos) << dot.out;
  EXPECT_EQ(std::count(dot.out.begin(), dot.out.end(), '>'), 6) << "six edges";

  const json frame = ctlJson({"frame", "--time", "0.5", "--json"});
  EXPECT_DOUBLE_EQ(frame["time"].get<double>(), 0.5);
  ASSERT_EQ(frame["nodes"].size(), 7u);
  const json& n = frame["nodes"][3];
  EXPECT_EQ(n["global"]["q"].size(), 4u);
  EXPECT_EQ(n["global"]["t"].size(), 3u);
  EXPECT_EQ(n["local"]["p"].size(), 3u);

  const json state = ctlJson({"state", "--json"});
  EXPECT_EQ(state["nodes"].size(), 7u);
  EXPECT_TRUE(state.contains("version"));
  EXPECT_TRUE(state["playback"].contains("playing"));
}

TEST_F(Tools, EveryMutatingCommandPrintsTheNewVersion) {
  const std::vector<std::vector<std::string>> commands = {
      {"select", "--layer", "2", "--node", "2"},
      {"freeze", "2", "--mode", "hold"},
      {"unfreeze", "2"},
      {"freeze", "3"},
      {"offset", "4", "--rot", "0,0,0.3", "--pivot", "0.01,0,0", "--trans", "0,0.1,0"},
      {"scale", "1", "--rot", "0.5", "--trans", "2"},
      {"timewarp", "5", "--speed", "2", "--delay", "0.1"},
      {"timewarp", "5", "--hold", "0.3"},
      {"timewarp", "5", "--release"},
      {"pause"},
      {"seek", "0.4"},
      {"speed", "0.5"},
      {"once"},
      {"loop"},
      {"play"},
      {"reset", "4"},
      {"reset"},
  };
  uint64_t last = ctlJson({"info", "--json"})["version"];
  for (const auto& c : commands) {
    const uint64_t v = version(c);
    EXPECT_EQ(v, last + 1) << c[0];
    last = v;
  }
  // Without --json: a plain line.
  const mhg::test::ProcessResult r = ctl({"freeze", "1"});
  EXPECT_EQ(r.out, "version " + std::to_string(last + 1) + "\n");
  const json state = ctlJson({"state", "--json"});
  EXPECT_EQ(state["nodes"][1]["freeze"], "rest");
  ctl({"reset"});
}

TEST_F(Tools, ErrorsGoToStderrWithANonZeroExit) {
  struct Case {
    std::vector<std::string> args;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {{"freeze", "99"}, "unknown node 99"},
      {{"offset", "1", "--rot", "nan,0,0"}, "must be finite"},
      {{"offset", "1", "--trans", "1,2"}, "is not x,y,z"},
      {{"scale", "1", "--rot", "inf"}, "must be finite"},
      {{"timewarp", "1", "--hold", "3"}, "hold"},
      {{"seek", "-2"}, "seek time"},
      {{"select", "--layer", "1", "--node", "0"}, "not layer 1"},
  };
  const uint64_t before = ctlJson({"info", "--json"})["version"];
  for (const Case& c : cases) {
    const mhg::test::ProcessResult r = ctl(c.args);
    EXPECT_NE(r.exitCode, 0) << c.args[0];
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
  EXPECT_EQ(ctlJson({"info", "--json"})["version"], before);
  const mhg::test::ProcessResult r =
      mhg::test::run({MHG_CTL_BIN, "--server", "127.0.0.1:1", "--timeout", "0.5", "info"}, 30);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find("cannot reach"), std::string::npos) << r.err;
}

TEST_F(Tools, WatchPrintsOneJsonLinePerFrame) {
  const mhg::test::ProcessResult r = ctl({"watch", "--seconds", "1", "--rate", "60", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  int lines = 0;
  uint64_t lastSeq = 0;
  while (std::getline(in, line)) {
    const json j = json::parse(line);
    for (const char* k : {"seq", "time", "version", "latency"}) EXPECT_TRUE(j.contains(k)) << k;
    EXPECT_GT(j["seq"].get<uint64_t>(), lastSeq);
    lastSeq = j["seq"];
    EXPECT_LT(j["latency"].get<double>(), 100.0);  // milliseconds
    ++lines;
  }
  EXPECT_GE(lines, 50);
  EXPECT_LE(lines, 62);
}

TEST_F(Tools, PythonExampleFreezesANodeAndPrintsFrames) {
  const mhg::test::ProcessResult r =
      mhg::test::run({"/usr/bin/env", "PYTHONPATH=" MHG_PYTHON_STUBS, MHG_PYTHON, MHG_PYTHON_EXAMPLE, "--server",
                      server_->address(), "--frames", "4"},
                     60);
  ASSERT_EQ(r.exitCode, 0) << r.err << r.out;
  EXPECT_NE(r.out.find("scene robot_arm"), std::string::npos);
  EXPECT_NE(r.out.find("finger_left [nc]"), std::string::npos) << r.out;
  const std::string last = r.out.substr(r.out.rfind('{'));
  const json summary = json::parse(last);
  EXPECT_EQ(summary["node"], 4);  // the deepest rc node: link4
  EXPECT_GE(summary["last_frame_version"].get<uint64_t>(), summary["freeze_version"].get<uint64_t>());
  EXPECT_EQ(summary["unfreeze_version"].get<uint64_t>(), summary["freeze_version"].get<uint64_t>() + 1);
  EXPECT_GE(summary["frames"].get<int>(), 4);
}

TEST_F(Tools, RenderWritesFramesThatShowTheMotion) {
  mhg::test::TempDir dir;
  const mhg::test::ProcessResult r =
      mhg::test::run({MHG_RENDER_BIN, "--server", server_->address(), "--out", dir.file("frames"), "--frames", "3",
                      "--width", "96", "--height", "72", "--start", "0.1", "--end", "0.4"},
                     60);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::vector<std::string> contents;
  for (int f = 0; f < 3; ++f) {
    const std::string path = dir.file("frames/frame_000" + std::to_string(f) + ".png");
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in) << path;
    contents.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    EXPECT_EQ(contents.back().substr(1, 3), "PNG");
  }
  EXPECT_NE(contents[0], contents[1]);  // the arm moved
  EXPECT_NE(r.out.find("time 0.2500"), std::string::npos) << r.out;
  const mhg::test::ProcessResult bad = mhg::test::run({MHG_RENDER_BIN, "--server", "127.0.0.1:1", "--out", dir.file("x")}, 30);
  EXPECT_NE(bad.exitCode, 0);
  EXPECT_NE(bad.err.find("cannot reach"), std::string::npos);
}
