// The journal of edits: what it records replays to the same state and version; a torn last
// record is dropped, damage before it and another model's journal are refused by name.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../support/random_tree.h"
#include "../support/temp_dir.h"
#include "mhg/control/journal.h"
#include "mhg/math/so3.h"

namespace mhg {
namespace {

std::shared_ptr<const MotionTree> tree() {
  std::vector<MotionNode> n(4);
  const int parent[] = {-1, 0, 1, 0};
  for (int i = 0; i < 4; ++i) {
    n[i].id = i;
    n[i].name = "n" + std::to_string(i);
    n[i].parent = parent[i];
    n[i].layer = parent[i] < 0 ? 0 : n[parent[i]].layer + 1;
    n[i].edge = i == 0 ? EdgeType::Root : EdgeType::Rigid;
    n[i].anchor = Vec3(0.1 * i, 0.2, 0.3);
    n[i].canonicalCenter = Vec3(0.05 * i, 0.1, -0.1);
  }
  return std::make_shared<const MotionTree>(n);
}

// A controller on its own clock, as a server process is.
struct Server {
  explicit Server(double start) : clock(start), controller(engine(), 2.0, 2.0, [this] { return clock; }) {}
  static std::shared_ptr<MotionEngine> engine() { return std::make_shared<MotionEngine>(tree(), test::randomBank(4, 7)); }
  double clock;
  MotionController controller;
};

const JournalIdentity kId{"four nodes", 1000, 4};

std::vector<Command> someEdits() {
  OffsetCommand off;
  off.node = 2;
  off.rot = Vec3(0.1, 0.2, -0.3);
  off.trans = Vec3(0.5, 0, 0.25);
  TimeWarpCommand warp;
  warp.node = 1;
  warp.speed = 0.5;
  warp.hold = 0.25;
  return {SelectCommand{"headset one", 1, 1}, FreezeCommand{3, FreezeMode::Hold}, off, warp,
          ScaleCommand{1, 0.5, 2.0},          PlaybackCommand{PlaybackCommand::Kind::Seek, 0.75},
          ResetCommand{3}};
}

bool sameState(const ControlState& a, const ControlState& b) {
  if (a.version != b.version || a.nodes.size() != b.nodes.size() || a.selections.size() != b.selections.size()) return false;
  for (size_t i = 0; i < a.nodes.size(); ++i) {
    const NodeControls &x = a.nodes[i], &y = b.nodes[i];
    if (x.freeze != y.freeze || x.offsetRot != y.offsetRot || x.offsetTrans != y.offsetTrans ||
        x.scaleRot != y.scaleRot || x.scaleTrans != y.scaleTrans || x.warp.speed != y.warp.speed ||
        x.warp.hold != y.warp.hold || !x.held.R.isApprox(y.held.R, 1e-12) || !x.held.T.isApprox(y.held.T, 1e-12))
      return false;
  }
  for (size_t i = 0; i < a.selections.size(); ++i)
    if (a.selections[i].client != b.selections[i].client || a.selections[i].node != b.selections[i].node) return false;
  return a.playback.anchorTime == b.playback.anchorTime && a.playback.anchorWall == b.playback.anchorWall;
}

TEST(Journal, WhatItRecordsReplaysToTheSameStateAndVersion) {
  test::TempDir dir;
  const std::string path = dir.file("journal");
  Server first(100.0);
  {
    Journal j(path, kId, first.controller);
    EXPECT_EQ(j.replayed(), 0u);
    for (const Command& c : someEdits()) {
      first.clock += 0.37;  // a hold freeze holds the pose of its moment
      ASSERT_TRUE(first.controller.apply(c).ok);
    }
    EXPECT_FALSE(first.controller.apply(FreezeCommand{99, FreezeMode::Rest}).ok) << "refused: not journaled";
  }
  // Another process, another clock: the same state, each edit at its own moment.
  Server second(5000.0);
  Journal j(path, kId, second.controller);
  EXPECT_EQ(j.replayed(), someEdits().size());
  EXPECT_TRUE(sameState(*first.controller.state(), *second.controller.state()));
  EXPECT_EQ(second.controller.state()->version, someEdits().size());
  // And goes on recording.
  ASSERT_TRUE(second.controller.apply(FreezeCommand{1, FreezeMode::Rest}).ok);
  Server third(9000.0);
  Journal again(path, kId, third.controller);
  EXPECT_EQ(again.replayed(), someEdits().size() + 1);
  EXPECT_TRUE(sameState(*second.controller.state(), *third.controller.state()));
}

TEST(Journal, ATornLastRecordIsDroppedAndDamageBeforeItRefused) {
  test::TempDir dir;
  const std::string path = dir.file("journal");
  {
    Server s(1.0);
    Journal j(path, kId, s.controller);
    for (const Command& c : someEdits()) ASSERT_TRUE(s.controller.apply(c).ok);
  }
  const auto size = std::filesystem::file_size(path);
  {
    std::ofstream(path, std::ios::app) << "1234abcd 8 12.5 - freeze 2 --mo";  // a crash mid-write
  }
  std::vector<std::string> warnings;
  {
    Server s(1.0);
    Journal j(path, kId, s.controller, [&](const std::string& w) { warnings.push_back(w); });
    EXPECT_EQ(j.replayed(), someEdits().size());
    EXPECT_EQ(s.controller.state()->version, someEdits().size());
  }
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("torn last record"), std::string::npos) << warnings[0];
  EXPECT_EQ(std::filesystem::file_size(path), size) << "cut back to the last whole record";

  // A changed byte in a record that is not the last: refused, naming the line.
  std::string text;
  {
    std::ifstream in(path);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  const size_t second = text.find('\n', text.find('\n') + 1) + 1;
  text[second + 12] = text[second + 12] == '1' ? '2' : '1';
  std::ofstream(path, std::ios::trunc) << text;
  Server s(1.0);
  try {
    Journal j(path, kId, s.controller);
    FAIL() << "a damaged journal was replayed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 3 is damaged"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.controller.state()->version, 1u) << "replayed up to the damage, and the server does not start";
}

TEST(Journal, AnotherModelsJournalIsRefusedByName) {
  test::TempDir dir;
  const std::string path = dir.file("journal");
  {
    Server s(1.0);
    Journal j(path, kId, s.controller);
    ASSERT_TRUE(s.controller.apply(FreezeCommand{1, FreezeMode::Rest}).ok);
  }
  Server s(1.0);
  try {
    Journal j(path, JournalIdentity{"robot_arm", 3000, 7}, s.controller);
    FAIL() << "another model's journal was replayed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("belongs to another model: scene 'four nodes'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("robot_arm"), std::string::npos) << e.what();
  }
  EXPECT_EQ(s.controller.state()->version, 0u);
  std::ofstream(dir.file("other")) << "hello\n";
  EXPECT_THROW(Journal(dir.file("other"), kId, s.controller), std::runtime_error);
  // Found by fuzz/journal_fuzz: a foreign header without its sizes made the message's
  // substr throw std::out_of_range, which is no runtime_error.
  std::ofstream(dir.file("sizeless")) << "mhg-journal 1 scene=66757a7a nodes=4\n";
  try {
    Journal(dir.file("sizeless"), kId, s.controller);
    FAIL() << "a foreign journal was replayed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("belongs to another model: scene 'fuzz' (sizes missing)"), std::string::npos)
        << e.what();
  }
}

TEST(Journal, CompactionKeepsASnapshotAndTheTail) {
  test::TempDir dir;
  const std::string path = dir.file("journal");
  Server first(10.0);
  size_t compactions = 0;
  {
    Journal j(path, kId, first.controller, {}, 5);
    for (int round = 0; round < 3; ++round)
      for (const Command& c : someEdits()) {
        first.clock += 0.21;
        ASSERT_TRUE(first.controller.apply(c).ok);
      }
    compactions = j.compactions();
  }
  EXPECT_EQ(compactions, 4u) << "21 edits: a snapshot before the 6th, 11th, 16th and 21st";
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_NE(lines[1].find(" snapshot 20 "), std::string::npos) << lines[1];
  EXPECT_EQ(lines.size(), 3u) << "the header, the snapshot and the edit since";
  Server second(777.0);
  Journal j(path, kId, second.controller, {}, 5);
  EXPECT_EQ(j.replayed(), 2u);
  EXPECT_TRUE(sameState(*first.controller.state(), *second.controller.state()));
  EXPECT_FALSE(std::filesystem::exists(path + ".compacting"));

  ControlState parsed;
  EXPECT_TRUE(parseSnapshot(snapshotText(*first.controller.state()), &parsed));
  EXPECT_TRUE(sameState(parsed, *first.controller.state()));
  EXPECT_FALSE(parseSnapshot("snapshot 3 playback 1", &parsed));
  EXPECT_FALSE(parseSnapshot(snapshotText(*first.controller.state()) + " 1", &parsed));
}

TEST(Journal, WhoMadeEachEditSurvivesReplayAndCompaction) {
  test::TempDir dir;
  const std::string path = dir.file("journal");
  Server first(10.0);
  {
    Journal j(path, kId, first.controller, {}, 3);
    ASSERT_TRUE(first.controller.apply(SelectCommand{"headset", 1, 1}, "vera").ok);
    ASSERT_TRUE(first.controller.apply(FreezeCommand{1, FreezeMode::Rest}, "ed").ok);
    ASSERT_TRUE(first.controller.apply(ScaleCommand{2, 0.5, std::nullopt}, "ada smith").ok);
    ASSERT_TRUE(first.controller.apply(PlaybackCommand{PlaybackCommand::Kind::Speed, 0.5}, "ed").ok);
    ASSERT_TRUE(first.controller.apply(OffsetCommand{3, std::nullopt, std::nullopt, Vec3(0.1, 0, 0)}, "").ok);
  }
  const ControlState& s = *first.controller.state();
  EXPECT_EQ(s.nodes[1].editedBy, "ed");
  EXPECT_EQ(s.nodes[2].editedBy, "ada smith");
  EXPECT_EQ(s.nodes[3].editedBy, "");
  EXPECT_EQ(s.playback.editedBy, "ed");
  EXPECT_EQ(s.selections[0].client, "headset") << "a selection is the client's, whoever sent it";
  // A compaction came after the third edit; the rest are records.
  Server second(500.0);
  Journal j(path, kId, second.controller, {}, 3);
  const ControlState& r = *second.controller.state();
  EXPECT_EQ(r.version, s.version);
  for (size_t n = 0; n < s.nodes.size(); ++n) EXPECT_EQ(r.nodes[n].editedBy, s.nodes[n].editedBy) << n;
  EXPECT_EQ(r.playback.editedBy, "ed");
  // Resetting every node marks each with who did it.
  ASSERT_TRUE(second.controller.apply(ResetCommand{-1}, "ada").ok);
  for (const NodeControls& n : second.controller.state()->nodes) EXPECT_EQ(n.editedBy, "ada");
}

TEST(Journal, Crc32IsTheIeeeOne) { EXPECT_EQ(crc32("123456789"), 0xCBF43926u); }

}  // namespace
}  // namespace mhg
