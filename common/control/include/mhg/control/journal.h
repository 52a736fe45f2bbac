#pragma once
// Edits that survive the server: every command the controller accepts is appended to a
// journal file and flushed to disk before it is acknowledged, and a server that starts on
// the same file replays it, so after a crash (kill -9) the control state, its version and
// every acknowledged edit are back.
//
// The file is text, one record a line, in the command table's words:
//   mhg-journal 1 scene=NAME gaussians=N nodes=M          (the model it belongs to)
//   CRC32 VERSION WALL CLIENT[:AUTHOR] COMMAND...          (names in hex; CLIENT - for none)
//   CRC32 snapshot VERSION STATE...                        (after a compaction)
// CRC32 covers the rest of its line. A record is replayed at its clock second WALL (the
// steady clock's, as the controller applied it), so a hold freeze holds the same pose.
// Compaction rewrites the file as its header, a snapshot of the whole control state and
// nothing else (atomically: a new file renamed over the old), once enough records follow
// the last snapshot; the records after it then go on as before.
#include <cstdint>
#include <functional>
#include <string>

#include "mhg/control/motion_controller.h"

namespace mhg {

struct JournalIdentity {
  std::string scene;
  uint64_t gaussians = 0;
  int nodes = 0;
  std::string header() const;  // the journal's first line
};

class Journal {
 public:
  using Warn = std::function<void(const std::string&)>;
  // Opens `path` (made when absent) for `identity`, replays it into `controller` (a fresh
  // one), then records every command the controller accepts. A torn last record (a crash
  // mid-write) is cut off with a warning. Throws std::runtime_error naming the file and the
  // problem: another model's journal, not a journal, a damaged record before the last, a
  // record that does not replay to its version, a file that cannot be written.
  // `compactAfter` records after the last snapshot make the next edit compact the file
  // first (0: never).
  Journal(std::string path, const JournalIdentity& identity, MotionController& controller, const Warn& warn = {},
          size_t compactAfter = 10000);
  ~Journal();  // stops recording
  Journal(const Journal&) = delete;
  Journal& operator=(const Journal&) = delete;

  size_t replayed() const { return replayed_; }  // records replayed at start (a snapshot counts one)
  size_t compactions() const { return compactions_; }
  const std::string& path() const { return path_; }

 private:
  std::string append(const Command& command, double wall, uint64_t version, const std::string& author);
  bool compact();

  std::string path_;
  std::string header_;
  MotionController& controller_;
  Warn warn_;
  size_t compactAfter_;
  size_t sinceSnapshot_ = 0;
  size_t compactions_ = 0;
  int fd_ = -1;
  size_t replayed_ = 0;
};

// A control state as one line of words (a journal's snapshot), and back; false when the
// text is not one.
std::string snapshotText(const ControlState& state);
bool parseSnapshot(const std::string& text, ControlState* state);

// CRC-32 (IEEE 802.3) of `text`.
uint32_t crc32(const std::string& text);

}  // namespace mhg
