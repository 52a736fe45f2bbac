#pragma once
// Sends the VR client's edits from a thread of its own, so that the frame loop never waits
// for the server. Edits go out in order; one with a key replaces an unsent one with the same
// key (a drag sends its newest offset, not every frame's). Each is checked by the command
// table first, against the scene's limits, and logged in its words.
#include <condition_variable>
#include <deque>
#include <mutex>
#include <string>
#include <thread>

#include "interaction.h"
#include "mhg/control/command_table.h"
#include "mhg/net/session.h"

namespace mhg::xr {

class EditSender {
 public:
  explicit EditSender(net::ClientSession& session);
  ~EditSender();  // sends nothing more; waits for the one in flight
  EditSender(const EditSender&) = delete;
  EditSender& operator=(const EditSender&) = delete;

  // Queues `edit`; an edit the command table refuses is not sent and becomes lastError().
  void post(const Edit& edit, const SceneLimits& limits);
  // The newest refusal (by the table or the server), for the readout; empty when the last
  // edit went through.
  std::string lastError() const;
  // Edits sent and refused so far.
  uint64_t sent() const;
  // Waits until nothing is queued or in flight (tests, shutdown).
  bool drain(double seconds);

 private:
  void run();

  net::ClientSession& session_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Edit> queue_;
  bool busy_ = false, stopping_ = false;
  std::string error_;
  uint64_t sent_ = 0;
  std::thread worker_;
};

}  // namespace mhg::xr
