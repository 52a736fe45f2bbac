#pragma once
// Latest-frame-wins writing for callback reactors: one write in flight, at most one message
// waiting; a newer message replaces the waiting one, so a slow reader gets fewer messages,
// never a queue, and never blocks whoever offers. `Base` is a grpc::ServerBidiReactor or
// grpc::ServerWriteReactor writing `Msg`.
#include <grpcpp/grpcpp.h>

#include <functional>
#include <mutex>

namespace mhg::server {

template <class Base, class Msg>
class LatestWriter : public Base {
 public:
  // Fills the next message with `fill` and sends it as soon as the stream is free.
  // A `sticky` message (an answer to a request) is not replaced by a later non-sticky one.
  // Returns false when the stream is finishing.
  bool offer(const std::function<void(Msg*)>& fill, bool sticky = false) {
    return offerTagged([&](Msg* m, const Preceding&) { fill(m); }, 0, sticky);
  }

  // The tags of the two messages the stream writes just before one (0: none, or untagged).
  struct Preceding {
    uint64_t last = 0, beforeLast = 0;
  };
  // offer() for a message tagged `tag` (a push round's id; 0 for none). `fill` also gets the
  // tags of the messages the stream writes just before this one, which a delta may refer to:
  // the one in flight, else the last written, and the one before it. A waiting message that is
  // replaced is never written, so it is never one of them; decided under the lock, so it
  // stays true.
  bool offerTagged(const std::function<void(Msg*, const Preceding&)>& fill, uint64_t tag, bool sticky = false) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (finishing_) return false;
      if (inFlight_) {
        if (hasPending_ && pendingSticky_ && !sticky) return true;  // keep the answer
        if (hasPending_) ++dropped_;
        fill(&pending_, {writingTag_, priorTag_});
        hasPending_ = true;
        pendingSticky_ = sticky;
        pendingTag_ = tag;
        return true;
      }
      fill(&writing_, {writingTag_, priorTag_});
      priorTag_ = writingTag_;
      writingTag_ = tag;
      inFlight_ = true;
    }
    // Outside the lock: called from a thread of ours, gRPC may run OnWriteDone (which takes
    // the lock) before StartWrite returns.
    this->StartWrite(&writing_);
    return true;
  }

  uint64_t dropped() const {
    std::lock_guard<std::mutex> lock(mu_);
    return dropped_;
  }

  // A message waits behind the one being written: another offer would only replace it.
  bool backedUp() const {
    std::lock_guard<std::mutex> lock(mu_);
    return inFlight_ && hasPending_;
  }

 protected:
  // Finishes with `status` once the write in flight (if any) completes; first call wins.
  void finishWhenIdle(const grpc::Status& status) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (finishing_) return;
      finishing_ = true;
      status_ = status;
      hasPending_ = false;
      if (inFlight_ || finished_) return;
      finished_ = true;
    }
    finishNow();
  }

  void OnWriteDone(bool ok) override {
    bool write = false, finish = false;
    {
      std::lock_guard<std::mutex> lock(mu_);
      inFlight_ = false;
      if (!ok) {  // the client is gone
        if (!finishing_) {
          finishing_ = true;
          status_ = grpc::Status(grpc::StatusCode::CANCELLED, "client went away");
        }
        hasPending_ = false;
      }
      if (hasPending_) {
        std::swap(writing_, pending_);
        priorTag_ = writingTag_;
        writingTag_ = pendingTag_;
        hasPending_ = false;
        inFlight_ = write = true;
      } else if (finishing_ && !finished_) {
        finished_ = finish = true;
      }
    }
    if (write) this->StartWrite(&writing_);
    if (finish) finishNow();
  }

  void OnCancel() override { finishWhenIdle(grpc::Status::CANCELLED); }

 private:
  // Once, outside the lock: Finish may run OnDone, which deletes the reactor, before it returns.
  void finishNow() {
    const grpc::Status status = status_;
    this->Finish(status);
  }

  mutable std::mutex mu_;
  Msg writing_, pending_;
  bool inFlight_ = false, hasPending_ = false, pendingSticky_ = false;
  bool finishing_ = false, finished_ = false;
  // The tags of writing_ (in flight or last written), of the one written before it, of pending_.
  uint64_t writingTag_ = 0, priorTag_ = 0, pendingTag_ = 0;
  grpc::Status status_;  // fixed once finishing_ is set
  uint64_t dropped_ = 0;
};

}  // namespace mhg::server
