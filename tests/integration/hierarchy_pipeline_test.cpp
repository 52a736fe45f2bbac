// The hierarchy stages as users run them: mhg-synth makes a robot arm with ground truth,
// mhg-train --stages init builds its hierarchy, decompose trains it on the images and refine
// mends it, into OUT/bundle, mhg-eval scores the parts,
// mhg-server --model serves the bundle and mhg-ctl controls it. From the ground-truth motion
// and from a deform stage trained on the images; and every bad input refused by name.
#include <gtest/gtest.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "../support/server_process.h"
#include "../support/temp_dir.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace mhg;

namespace {

std::string synthArm(const test::TempDir& dir, int train = 50) {
  const std::string data = (dir.path() / "arm").string();
  const test::ProcessResult r =
      test::run({MHG_SYNTH_BIN, "--scene", "robot_arm", "--seed", "2", "--gaussians", "2000", "--width", "32",
                 "--height", "32", "--train", std::to_string(train), "--val", "2", "--test", "10", "--out", data},
                120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return data;
}

json evalJson(const std::vector<std::string>& extra) {
  std::vector<std::string> args{MHG_EVAL_BIN, "--json"};
  args.insert(args.end(), extra.begin(), extra.end());
  const test::ProcessResult r = test::run(args, 120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return json::parse(r.out, nullptr, false);
}

test::ProcessResult ctl(const test::ServerProcess& server, std::vector<std::string> args) {
  args.insert(args.begin(), {MHG_CTL_BIN, "--server", server.address()});
  return test::run(args, 30);
}

}  // namespace

TEST(HierarchyPipeline, AGroundTruthRunFindsThePartsAndIsServedAndControlled) {
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "out").string();
  const auto start = std::chrono::steady_clock::now();
  test::ProcessResult r =
      test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--stages", "init", "--deform-source", "gt"}, 120);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_LT(seconds, 60.0);
  EXPECT_NE(r.out.find("bundle: " + out + "/bundle"), std::string::npos) << r.out;
  for (const char* f : {"bundle.json", "gaussians.ply", "networks.pt", "init.json", "hierarchy_init.dot", "model.json"})
    EXPECT_TRUE(fs::exists(fs::path(out) / "init" / f)) << f;
  const json report = json::parse(std::ifstream(fs::path(out) / "init" / "init.json"), nullptr, false);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["nodes"].size(), 7u) << "a base, four links and two fingers";
  std::ifstream dot(fs::path(out) / "init" / "hierarchy_init.dot");
  EXPECT_NE(std::string(std::istreambuf_iterator<char>(dot), {}).find("digraph"), std::string::npos);

  // Scored against the true parts, as served (per node) and as composed per Gaussian.
  const json served = evalJson({"--bundle", out + "/bundle", "--split", "test"});
  EXPECT_GT(served["miou"].get<double>(), 0.8);
  EXPECT_GT(served["psnr"].get<double>(), 35.0);
  EXPECT_EQ(served["nodes"], 7);
  EXPECT_EQ(served["motion"], "per-node");
  const std::string renders = (dir.path() / "renders").string();
  const json composed =
      evalJson({"--bundle", out + "/bundle", "--split", "test", "--motion", "per-gaussian", "--render-out", renders});
  EXPECT_TRUE(fs::exists(fs::path(renders) / "side_by_side.png"));
  EXPECT_TRUE(fs::exists(fs::path(renders) / "r_000.png"));
  EXPECT_GT(composed["psnr"].get<double>(), 25.0);

  // Served and controlled: freezing a node at rest holds it at the identity.
  test::ServerProcess server({"--model", out + "/bundle"});
  r = ctl(server, {"--json", "info"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["nodes"], 7);
  EXPECT_EQ(json::parse(r.out)["name"], "robot_arm");
  auto turn = [&](const char* t) {  // |w| of node 2's local rotation at time t
    const json f = json::parse(ctl(server, {"--json", "frame", "--time", t, "--node", "2"}).out);
    return std::abs(f["nodes"][0]["local"]["q"][0].get<double>());
  };
  double least = 1;
  for (const char* t : {"0.1", "0.3", "0.5", "0.7", "0.9"}) least = std::min(least, turn(t));
  EXPECT_LT(least, 0.999) << "node 2 turns";
  r = ctl(server, {"freeze", "2"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  for (const char* t : {"0.1", "0.3", "0.5", "0.7", "0.9"})
    EXPECT_NEAR(turn(t), 1.0, 1e-6) << "frozen at rest, t = " << t;
  server.stop();
}

TEST(HierarchyPipeline, DecompositionTrainsTheServedMotionOnTheImages) {
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "out").string();
  test::ProcessResult r = test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--stages", "init,decompose",
                                     "--deform-source", "gt", "--set", "decompose_iterations=400", "--threads", "1"},
                                    400);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("decompose: 400 iterations"), std::string::npos) << r.out;
  for (const char* f :
       {"bundle.json", "gaussians.ply", "networks.pt", "decompose.json", "hierarchy_decompose.dot", "model.json"})
    EXPECT_TRUE(fs::exists(fs::path(out) / "decompose" / f)) << f;
  const json provenance = json::parse(std::ifstream(fs::path(out) / "bundle" / "bundle.json"), nullptr, false);
  ASSERT_TRUE(provenance.is_object());
  EXPECT_NE(provenance.dump().find("decompose"), std::string::npos) << "OUT/bundle is the decomposed one";
  // What the images teach the served motion: better on unseen views than the distilled start.
  const json before = evalJson({"--bundle", out + "/init", "--split", "test"});
  const json after = evalJson({"--bundle", out + "/bundle", "--split", "test"});
  EXPECT_GT(after["psnr"].get<double>(), before["psnr"].get<double>());
  EXPECT_GT(after["miou"].get<double>(), 0.8);
  EXPECT_EQ(after["nodes"], before["nodes"]);
  // The networks flattened to the served motion: the paper's per-Gaussian composition draws
  // what the server serves.
  const json report = json::parse(std::ifstream(fs::path(out) / "decompose" / "decompose.json"), nullptr, false);
  ASSERT_TRUE(report.is_object() && report["flattening"].is_object()) << report.dump();
  EXPECT_LT(report["flattening"]["gap_after"].get<double>(), report["flattening"]["gap_before"].get<double>());
  const json perGaussian = evalJson({"--bundle", out + "/bundle", "--split", "test", "--motion", "per-gaussian"});
  EXPECT_NEAR(perGaussian["psnr"].get<double>(), after["psnr"].get<double>(), 0.3);
  test::ServerProcess server({"--model", out + "/bundle"});
  r = ctl(server, {"--json", "info"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["nodes"], before["nodes"]);
  server.stop();
  // Without its predecessor: named. A finished one is kept with --resume.
  const std::string other = (dir.path() / "other").string();
  r = test::run({MHG_TRAIN_BIN, "--data", data, "--out", other, "--stages", "decompose"}, 60);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find(other + "/init"), std::string::npos) << r.err;
  r = test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--stages", "decompose", "--resume"}, 60);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("finished"), std::string::npos) << r.err;
}

// The whole pipeline from the ground-truth motion: refinement mends the initial hierarchy and
// stops when a round finds nothing; with a split threshold that fires on a bending finger,
// rounds that change the tree and retrain it, and a bundle that is served and controlled.
TEST(HierarchyPipeline, RefinementChangesTheTreeAndTheResultIsServedAndControlled) {
  test::TempDir dir;
  const std::string data = synthArm(dir), out = (dir.path() / "out").string();
  test::ProcessResult r = test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--stages", "init,decompose,refine",
                                     "--deform-source", "gt", "--set", "decompose_iterations=100", "--set",
                                     "refine_iterations=100", "--set", "refine_mask_share=1", "--threads", "1"},
                                    400);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  // Parts from the masks leave a few boundary Gaussians in the wrong node: reassigned by their
  // motion, and the rounds end when one finds nothing, with the true seven nodes. (The masks'
  // own reassignment, off here, moves a few Gaussians at the joints every round, where the
  // masks' hard edges and the exact motion disagree.)
  EXPECT_NE(r.out.find("(converged)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("7 -> 7 nodes"), std::string::npos) << r.out;
  for (const char* f :
       {"bundle.json", "networks.pt", "refine.json", "operations.jsonl", "hierarchy_final.dot", "model.json"})
    EXPECT_TRUE(fs::exists(fs::path(out) / "refine" / f)) << f;

  r = test::run(
      {MHG_TRAIN_BIN, "--data", data, "--out", out, "--stages", "refine", "--deform-source", "gt", "--overwrite",
       "--set", "refine_split=1.05", "--set", "refine_rounds=2", "--set", "refine_iterations=100", "--threads", "1"},
      400);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json report = json::parse(std::ifstream(fs::path(out) / "refine" / "refine.json"), nullptr, false);
  ASSERT_TRUE(report.is_object());
  EXPECT_GT(report["nodes_after"].get<int>(), 7) << r.out;
  EXPECT_EQ(report["iterations"], 200) << "both rounds trained";
  std::ifstream ops(fs::path(out) / "refine" / "operations.jsonl");
  size_t splits = 0;
  for (std::string line; std::getline(ops, line);) {
    const json op = json::parse(line, nullptr, false);
    ASSERT_TRUE(op.is_object()) << line;
    for (const char* key : {"round", "op", "node", "gaussians", "value", "threshold"})
      EXPECT_TRUE(op.contains(key)) << line;
    if (op["op"] != "split") continue;
    ++splits;
    EXPECT_GT(op["value"].get<double>(), op["threshold"].get<double>()) << line;
  }
  EXPECT_GE(splits, 1u);
  const json served = evalJson({"--bundle", out + "/bundle", "--split", "test"});
  EXPECT_EQ(served["nodes"], report["nodes_after"]);
  // New nodes start where their Gaussians were (a constrained split-off at rest, a removed
  // node's network kept when it was the larger), so the changed tree still renders the arm.
  EXPECT_GT(served["psnr"].get<double>(), 32.0);

  test::ServerProcess server({"--model", out + "/bundle"});
  r = ctl(server, {"--json", "info"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["nodes"], report["nodes_after"]);
  const std::string last = std::to_string(report["nodes_after"].get<int>() - 1);
  auto frame = [&]() { return json::parse(ctl(server, {"--json", "frame", "--time", "0.4", "--node", last}).out); };
  ASSERT_EQ(ctl(server, {"freeze", last}).exitCode, 0);
  EXPECT_NEAR(std::abs(frame()["nodes"][0]["local"]["q"][0].get<double>()), 1.0, 1e-6) << "frozen at rest";
  server.stop();
}

TEST(HierarchyPipeline, AnInterruptedDecompositionResumesWhereItStopped) {
  test::TempDir dir;
  const std::string data = synthArm(dir, 8), out = (dir.path() / "out").string();
  ASSERT_EQ(test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--stages", "init", "--deform-source", "gt",
                       "--set", "distill_steps=50"},
                      120)
                .exitCode,
            0);
  std::vector<std::string> decompose{MHG_TRAIN_BIN,
                                     "--data",
                                     data,
                                     "--out",
                                     out,
                                     "--stages",
                                     "decompose",
                                     "--threads",
                                     "1",
                                     "--set",
                                     "decompose_iterations=1000000"};
  test::ChildProcess p(decompose);
  std::this_thread::sleep_for(std::chrono::seconds(5));
  const test::ProcessResult r = p.stop(SIGINT, 60);
  EXPECT_EQ(r.exitCode, 130) << r.err;
  int stoppedAt = -1;
  const size_t at = r.err.find("decompose interrupted at iteration ");
  ASSERT_NE(at, std::string::npos) << r.err;
  std::sscanf(r.err.c_str() + at, "decompose interrupted at iteration %d", &stoppedAt);
  EXPECT_GE(stoppedAt, 1);
  EXPECT_FALSE(fs::exists(fs::path(out) / "decompose" / "model.json")) << "unfinished";
  EXPECT_TRUE(fs::exists(fs::path(out) / "decompose" / "networks.pt"));
  decompose.back() = "decompose_iterations=" + std::to_string(stoppedAt + 20);
  decompose.push_back("--resume");
  // A broken record of the iteration is named, and nothing is lost.
  const fs::path progress = fs::path(out) / "decompose" / "progress.json";
  const std::string record((std::istreambuf_iterator<char>(std::ifstream(progress).rdbuf())), {});
  std::ofstream(progress) << "{\"iteration\": \"many\"}";
  const test::ProcessResult broken = test::run(decompose, 60);
  EXPECT_EQ(broken.exitCode, 1);
  EXPECT_NE(broken.err.find("progress.json"), std::string::npos) << broken.err;
  EXPECT_TRUE(fs::exists(fs::path(out) / "decompose" / "networks.pt"));
  std::ofstream(progress) << record;
  const test::ProcessResult more = test::run(decompose, 120);
  EXPECT_EQ(more.exitCode, 0) << more.err;
  EXPECT_NE(more.err.find("resuming at iteration " + std::to_string(stoppedAt)), std::string::npos) << more.err;
  EXPECT_TRUE(fs::exists(fs::path(out) / "decompose" / "model.json"));
  EXPECT_FALSE(fs::exists(fs::path(out) / "decompose" / "progress.json"));
}

TEST(HierarchyPipeline, AnInterruptedRefinementResumesInItsRound) {
  test::TempDir dir;
  const std::string data = synthArm(dir, 8), out = (dir.path() / "out").string();
  ASSERT_EQ(test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--stages", "init,decompose", "--deform-source",
                       "gt", "--set", "distill_steps=50", "--set", "decompose_iterations=20"},
                      120)
                .exitCode,
            0);
  std::vector<std::string> refine{MHG_TRAIN_BIN,
                                  "--data",
                                  data,
                                  "--out",
                                  out,
                                  "--stages",
                                  "refine",
                                  "--deform-source",
                                  "gt",
                                  "--threads",
                                  "1",
                                  "--set",
                                  "refine_split=1.05",
                                  "--set",
                                  "refine_rounds=1",
                                  "--set",
                                  "refine_iterations=1000000"};
  test::ChildProcess p(refine);
  std::this_thread::sleep_for(std::chrono::seconds(6));
  const test::ProcessResult r = p.stop(SIGINT, 60);
  EXPECT_EQ(r.exitCode, 130) << r.err;
  int stoppedAt = -1;
  const size_t at = r.err.find("refine interrupted at iteration ");
  ASSERT_NE(at, std::string::npos) << r.err;
  std::sscanf(r.err.c_str() + at, "refine interrupted at iteration %d", &stoppedAt);
  EXPECT_GE(stoppedAt, 1);
  const fs::path folder = fs::path(out) / "refine";
  EXPECT_FALSE(fs::exists(folder / "model.json")) << "unfinished";
  const json progress = json::parse(std::ifstream(folder / "progress.json"), nullptr, false);
  ASSERT_TRUE(progress.is_object());
  EXPECT_EQ(progress["round"], 1);
  EXPECT_EQ(progress["iteration"], stoppedAt);
  size_t lines = 0;
  std::ifstream ops(folder / "operations.jsonl");
  for (std::string line; std::getline(ops, line);) ++lines;
  EXPECT_GT(lines, 0u) << "the round's operations are kept";
  refine.back() = "refine_iterations=" + std::to_string(stoppedAt + 20);
  refine.push_back("--resume");
  // The Gaussians the masks moved are recorded; a broken record is named, and nothing is lost.
  ASSERT_TRUE(progress.contains("mask_moved") && progress["mask_moved"].is_array());
  json broken = progress;
  broken["mask_moved"] = json::array({-1});
  std::ofstream(folder / "progress.json") << broken.dump();
  const test::ProcessResult refused = test::run(refine, 60);
  EXPECT_EQ(refused.exitCode, 1);
  EXPECT_NE(refused.err.find("progress.json"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("mask_moved"), std::string::npos) << refused.err;
  std::ofstream(folder / "progress.json") << progress.dump();
  const test::ProcessResult more = test::run(refine, 120);
  EXPECT_EQ(more.exitCode, 0) << more.err;
  EXPECT_NE(more.err.find("resuming round 1 at iteration " + std::to_string(stoppedAt)), std::string::npos) << more.err;
  const json report = json::parse(std::ifstream(folder / "refine.json"), nullptr, false);
  ASSERT_TRUE(report.is_object());
  EXPECT_EQ(report["iterations"], stoppedAt + 20);
  EXPECT_EQ(report["operations"], lines) << "the resumed run did not refine again";
  EXPECT_FALSE(fs::exists(folder / "progress.json"));
}

TEST(HierarchyPipeline, AShortRunFromImagesGivesAServedBundle) {
  test::TempDir dir;
  const std::string data = synthArm(dir, 12), out = (dir.path() / "out").string();
  const test::ProcessResult r =
      test::run({MHG_TRAIN_BIN, "--data", data, "--out", out, "--stages", "deform,init", "--iterations", "200", "--set",
                 "initial_gaussians=2000", "--set", "max_gaussians=4000", "--set", "distill_steps=300",
                 "--init-box=-1,-1,-0.2,1,1,1.8"},
                600);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json report = json::parse(std::ifstream(fs::path(out) / "init" / "init.json"), nullptr, false);
  ASSERT_TRUE(report.is_object());
  EXPECT_NE(report["source"].get<std::string>().find("/deform"), std::string::npos);
  const json score = evalJson({"--bundle", out + "/bundle", "--split", "val"});
  EXPECT_GT(score["psnr"].get<double>(), 12.0) << "better than an empty image";
  test::ServerProcess server({"--model", out + "/bundle"});
  const test::ProcessResult info = ctl(server, {"--json", "info"});
  ASSERT_EQ(info.exitCode, 0) << info.err;
  EXPECT_EQ(json::parse(info.out)["nodes"], report["nodes"].size());
  EXPECT_EQ(ctl(server, {"freeze", "0"}).exitCode, 0);
  server.stop();
}

TEST(HierarchyPipeline, BadInputIsRefusedByName) {
  test::TempDir dir;
  const std::string data = synthArm(dir, 4), out = (dir.path() / "out").string();
  auto train = [&](std::vector<std::string> extra) {
    std::vector<std::string> args{MHG_TRAIN_BIN, "--data", data, "--out", out};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::run(args, 120);
  };
  // A stage without its predecessor's folder.
  test::ProcessResult r = train({"--stages", "init"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find(out + "/deform"), std::string::npos) << r.err;
  // gt without gt/.
  const std::string plain = (dir.path() / "plain").string();
  fs::create_directories(plain);
  fs::copy_file(fs::path(data) / "transforms_train.json", fs::path(plain) / "transforms_train.json");
  r = test::run({MHG_TRAIN_BIN, "--data", plain, "--out", out, "--stages", "init", "--deform-source", "gt"}, 60);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find(plain + "/gt"), std::string::npos) << r.err;
  // A truncated trajectory file.
  const fs::path traj = fs::path(data) / "gt" / "trajectories.f32";
  const std::string saved = (dir.path() / "traj.f32").string();
  fs::copy_file(traj, saved);
  fs::resize_file(traj, fs::file_size(traj) / 2);
  r = train({"--stages", "init", "--deform-source", "gt"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("trajectories.f32"), std::string::npos) << r.err;
  fs::copy_file(saved, traj, fs::copy_options::overwrite_existing);
  // An unknown stage, a deform stage with the gt source, a bad profile field.
  r = train({"--stages", "init,refined", "--deform-source", "gt"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("refined"), std::string::npos) << r.err;
  r = train({"--stages", "deform,init", "--deform-source", "gt"});
  EXPECT_EQ(r.exitCode, 2);
  r = train({"--stages", "init", "--deform-source", "gt", "--set", "nc_cost=1"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("nc_cost"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(fs::path(out) / "init" / "model.json"));
  // A finished stage is kept with --resume, redone with --overwrite, refused otherwise.
  ASSERT_EQ(train({"--stages", "init", "--deform-source", "gt", "--set", "distill_steps=50"}).exitCode, 0);
  r = train({"--stages", "init", "--deform-source", "gt"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("--resume keeps it, --overwrite redoes it"), std::string::npos) << r.err;
  r = train({"--stages", "init", "--deform-source", "gt", "--resume"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("finished"), std::string::npos) << r.err;
  r = train({"--stages", "init", "--deform-source", "gt", "--overwrite", "--set", "distill_steps=50"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  // Refinement without a decomposition.
  r = train({"--stages", "refine", "--deform-source", "gt"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find(out + "/decompose"), std::string::npos) << r.err;
  // mhg-eval on what is not a bundle.
  r = test::run({MHG_EVAL_BIN, "--bundle", data}, 30);
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("bundle.json"), std::string::npos) << r.err;
}
