// What deploy/ gives an operator: the Kubernetes manifests parse and name only flags the
// binaries have, their probe command answers for a real server with TLS, a new scene's
// manifest is made from the template, and the container's runtime packages provide every
// library the binaries load.
#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "../support/certificates.h"
#include "../support/server_process.h"
#include "../support/temp_dir.h"

using namespace mhg;
using nlohmann::json;

namespace {

const std::string kDeploy = std::string(MHG_SOURCE_DIR) + "/deploy";

// Every YAML document of `files`, as JSON (Debian's python3-yaml does the parsing).
json yamlDocuments(const std::vector<std::string>& files) {
  std::vector<std::string> argv = {MHG_PYTHON, "-c",
                                   "import json, sys, yaml\n"
                                   "docs = []\n"
                                   "for f in sys.argv[1:]:\n"
                                   "    docs += [d for d in yaml.safe_load_all(open(f)) if d is not None]\n"
                                   "print(json.dumps(docs))\n"};
  argv.insert(argv.end(), files.begin(), files.end());
  const test::ProcessResult r = test::run(argv);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return r.exitCode == 0 ? json::parse(r.out) : json::array();
}

const json* find(const json& docs, const std::string& kind) {
  for (const json& d : docs)
    if (d.value("kind", "") == kind) return &d;
  return nullptr;
}

// The --flags a binary's --help lists (its subcommand's, with `sub`).
std::set<std::string> helpFlags(const std::string& bin, const std::string& sub = "") {
  std::vector<std::string> argv = {bin};
  if (!sub.empty()) argv.push_back(sub);
  argv.push_back("--help");
  const test::ProcessResult r = test::run(argv);
  std::set<std::string> flags;
  std::istringstream in(r.out);
  std::string word;
  while (in >> word) {
    for (size_t at = word.find("--"); at != std::string::npos; at = word.find("--", at + 2)) {
      size_t end = at + 2;
      while (end < word.size() && (std::isalnum(static_cast<unsigned char>(word[end])) || word[end] == '-')) ++end;
      flags.insert(word.substr(at, end - at));
    }
  }
  return flags;
}

std::string flagOf(const std::string& arg) { return arg.substr(0, arg.find('=')); }

const json& container(const json& deployment) { return deployment["spec"]["template"]["spec"]["containers"][0]; }

}  // namespace

TEST(Deploy, ManifestsParseAndNameOnlyRealFlags) {
  const json docs = yamlDocuments({kDeploy + "/k8s/scene.yaml", kDeploy + "/k8s/ingress.yaml"});
  const json* deployment = find(docs, "Deployment");
  const json* service = find(docs, "Service");
  const json* ingress = find(docs, "Ingress");
  ASSERT_TRUE(deployment && service && ingress && find(docs, "PersistentVolumeClaim"));
  EXPECT_EQ((*deployment)["spec"]["replicas"], 1) << "a scene's state has one owner";
  const json& c = container(*deployment);

  const std::set<std::string> serverFlags = helpFlags(MHG_SERVER_BIN);
  ASSERT_TRUE(serverFlags.count("--listen"));
  for (const json& a : c["args"]) EXPECT_TRUE(serverFlags.count(flagOf(a))) << a << " is not an mhg-server flag";

  const std::set<std::string> ctlFlags = helpFlags(MHG_CTL_BIN), healthFlags = helpFlags(MHG_CTL_BIN, "health");
  for (const char* probe : {"readinessProbe", "livenessProbe"}) {
    const json& command = c[probe]["exec"]["command"];
    ASSERT_GE(command.size(), 2u) << probe;
    EXPECT_EQ(command[0], "mhg-ctl");
    EXPECT_EQ(command.back(), "health");
    for (size_t i = 1; i + 1 < command.size(); ++i)
      EXPECT_TRUE(ctlFlags.count(flagOf(command[i])) || healthFlags.count(flagOf(command[i]))) << command[i];
  }
  EXPECT_TRUE(c["resources"]["requests"].contains("cpu"));
  EXPECT_TRUE(c["resources"]["requests"].contains("memory"));

  // The service reaches the container's port, and the ingress the service, by name.
  const std::string port = c["ports"][0]["name"];
  EXPECT_EQ((*service)["spec"]["ports"][0]["targetPort"], port);
  EXPECT_EQ((*service)["spec"]["selector"], (*deployment)["spec"]["template"]["metadata"]["labels"]);
  const json& backend = (*ingress)["spec"]["rules"][0]["http"]["paths"][0]["backend"]["service"];
  EXPECT_EQ(backend["name"], (*service)["metadata"]["name"]);
  EXPECT_EQ(backend["port"]["name"], (*service)["spec"]["ports"][0]["name"]);
  EXPECT_EQ((*ingress)["metadata"]["annotations"]["nginx.ingress.kubernetes.io/backend-protocol"], "GRPCS");
}

TEST(Deploy, TheProbeAnswersForAServerWithTlsAndTokens) {
  test::TempDir dir;
  const test::Certificates certs = test::makeCertificates(dir);
  const test::ProcessResult token = test::run(
      {MHG_SERVER_BIN, "--add-token", "probe-test", "--auth", dir.file("auth"), "--token-out", dir.file("token")});
  ASSERT_EQ(token.exitCode, 0) << token.err;
  auto server = std::make_unique<test::ServerProcess>(std::vector<std::string>{
      "--scene", "robot_arm", "--gaussians", "3000", "--sh-degree", "1", "--fit-steps", "300", "--cache",
      MHG_TEST_CACHE_DIR, "--tls-cert", certs.serverCert, "--tls-key", certs.serverKey, "--auth", dir.file("auth")});

  // The manifest's own readiness command, pointed at this server and its CA (no token).
  const json docs = yamlDocuments({kDeploy + "/k8s/scene.yaml"});
  ASSERT_TRUE(find(docs, "Deployment"));
  std::vector<std::string> command = {MHG_CTL_BIN};
  for (const json& part : container(*find(docs, "Deployment"))["readinessProbe"]["exec"]["command"]) {
    const std::string p = part;
    if (p == "mhg-ctl") continue;
    if (flagOf(p) == "--server")
      command.push_back("--server=" + server->address());
    else if (flagOf(p) == "--tls-ca")
      command.push_back("--tls-ca=" + certs.ca);
    else if (flagOf(p) == "--tls-server-name")
      command.push_back("--tls-server-name=localhost");
    else
      command.push_back(p);
  }
  const test::ProcessResult ready = test::run(command);
  EXPECT_EQ(ready.exitCode, 0) << ready.err;
  EXPECT_EQ(ready.out, "SERVING\n");

  server->stop();
  const test::ProcessResult gone = test::run(command);
  EXPECT_NE(gone.exitCode, 0);
  EXPECT_NE(gone.err.find("UNAVAILABLE"), std::string::npos) << gone.err;
}

TEST(Deploy, ANewScenesManifestIsMadeFromTheTemplate) {
  test::TempDir dir;
  const test::ProcessResult made = test::run({kDeploy + "/k8s/new-scene.sh", "lego", "--model=/models/lego"});
  ASSERT_EQ(made.exitCode, 0) << made.err;
  std::ofstream(dir.file("lego.yaml")) << made.out;
  const json docs = yamlDocuments({dir.file("lego.yaml")});
  const json* deployment = find(docs, "Deployment");
  ASSERT_TRUE(deployment);
  EXPECT_EQ((*deployment)["metadata"]["name"], "mhg-lego");
  EXPECT_EQ((*find(docs, "Service"))["metadata"]["name"], "mhg-lego");
  const json& args = container(*deployment)["args"];
  EXPECT_NE(std::find(args.begin(), args.end(), "--model=/models/lego"), args.end());
  for (const json& a : args) EXPECT_NE(flagOf(a), "--scene");
  EXPECT_EQ(made.out.find("robot-arm"), std::string::npos);

  const test::ProcessResult bad = test::run({kDeploy + "/k8s/new-scene.sh", "Not_A_Name", "--scene=pendulum"});
  EXPECT_EQ(bad.exitCode, 2);
  EXPECT_NE(bad.err.find("NAME"), std::string::npos) << bad.err;
}

// Every library the two binaries load comes from a runtime package the Containerfile
// installs, or one of their dependencies (as dpkg records them here), or the slim base.
TEST(Deploy, TheContainersRuntimePackagesProvideWhatTheBinariesLoad) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "a sanitizer build loads its runtime, which no container has";
#endif
  std::ifstream in(kDeploy + "/container/Containerfile");
  ASSERT_TRUE(in) << "no Containerfile";
  const std::string file((std::istreambuf_iterator<char>(in)), {});
  const size_t runtime = file.find("FROM debian:12-slim");
  ASSERT_NE(runtime, std::string::npos);
  std::set<std::string> wanted;
  {
    std::istringstream words(file.substr(runtime, file.find("&&", file.find("install", runtime)) - runtime));
    std::string w;
    bool listing = false;
    while (words >> w) {
      if (w == "--no-install-recommends")
        listing = true;
      else if (listing && w != "\\")
        wanted.insert(w);
    }
  }
  ASSERT_TRUE(wanted.count("libtorch1.13")) << "runtime packages not found in the Containerfile";
  // Depends and Pre-Depends of every installed package, in one dpkg-query.
  const test::ProcessResult status =
      test::run({"/usr/bin/dpkg-query", "-W", "-f=${Package}\t${Depends}, ${Pre-Depends}\n"}, 120);
  ASSERT_EQ(status.exitCode, 0) << status.err;
  std::map<std::string, std::vector<std::string>> depends;
  std::istringstream lines(status.out);
  for (std::string line; std::getline(lines, line);) {
    const size_t tab = line.find('\t');
    if (tab == std::string::npos) continue;
    std::vector<std::string>& d = depends[line.substr(0, tab)];
    std::string alternatives = line.substr(tab + 1);
    for (char& ch : alternatives)
      if (ch == '|') ch = ',';
    std::istringstream items(alternatives);
    for (std::string item; std::getline(items, item, ',');) {
      std::istringstream name(item);
      std::string n;
      if (name >> n) d.push_back(n.substr(0, n.find(':')));
    }
  }
  std::set<std::string> available = {"libc6", "libstdc++6", "libgcc-s1"};  // in debian:12-slim
  std::vector<std::string> todo(wanted.begin(), wanted.end());
  while (!todo.empty()) {
    const std::string p = todo.back();
    todo.pop_back();
    if (!available.insert(p).second && !wanted.count(p)) continue;
    for (const std::string& d : depends[p])
      if (!available.count(d)) todo.push_back(d);
  }

  for (const char* bin : {MHG_SERVER_BIN, MHG_CTL_BIN}) {
    const test::ProcessResult ldd =
        test::run({"/bin/sh", "-c", std::string("ldd '") + bin + "' | awk '/=> \\//{print $3}'"});
    ASSERT_EQ(ldd.exitCode, 0) << ldd.err;
    // One dpkg -S for every library (by its real path; some are found only by the link).
    std::string paths;
    int checked = 0;
    std::istringstream libs(ldd.out);
    for (std::string lib; libs >> lib; ++checked) paths += " '" + lib + "' \"$(readlink -f '" + lib + "')\"";
    const test::ProcessResult owners = test::run({"/bin/sh", "-c", "dpkg -S" + paths + " 2>/dev/null; true"});
    std::istringstream found(owners.out);
    for (std::string line; std::getline(found, line);) {
      const std::string package = line.substr(0, line.find(':'));
      EXPECT_TRUE(available.count(package)) << bin << " loads " << line.substr(line.find(": ") + 2) << " from "
                                            << package << ", which the container does not install";
    }
    EXPECT_GT(checked, 5) << bin;
  }
}
