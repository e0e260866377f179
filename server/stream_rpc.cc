#include "server/stream_rpc.h"

#include <chrono>
#include <utility>

namespace palletdock::server {

void StreamRpc::Await(const Method* method) {
  if (!method->ledger->receiving()) return;
  auto* call = new StreamRpc(method);
  call->context_.AsyncNotifyWhenDone(&call->done_event_);
  method->request(&call->context_, &call->stream_, method->queue, &call->arrived_);
}

StreamRpc::StreamRpc(const Method* method) : method_(method) { method_->ledger->CallMade(); }

StreamRpc::~StreamRpc() { method_->ledger->CallGone(); }

void StreamRpc::Arrived(bool ok) {
  if (!ok) {  // no call came: the done event never does either
    delete this;
    return;
  }
  Await(method_);
  handler_ = method_->make_handler(this);
  handler_->OnArrival(nullptr);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (!closing_) StartReadLocked();
  }
  Release();
}

void StreamRpc::StartReadLocked() {
  references_.fetch_add(1);
  stream_.Read(&read_, &read_done_);
}

void StreamRpc::ReadDone(bool ok) {
  if (ok) {
    bool closing = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      closing = closing_.has_value();
    }
    if (!closing) handler_->OnMessage(&read_);
    std::lock_guard<std::mutex> lock(mutex_);
    if (closing_) {
    } else if (writes_.size() > kMaxQueuedWrites) {
      read_paused_ = true;
    } else {
      StartReadLocked();
    }
  } else {
    bool tell_now = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      reads_ended_ = true;
      tell_now = done_ || closing_.has_value();
      if (!tell_now) {  // a cancel, or the client's half close? The done event says.
        waiting_for_done_ = true;
        references_.fetch_add(1);
        done_wait_.Set(method_->queue, std::chrono::system_clock::now() + kDoneWait,
                       &done_wait_over_);
      }
    }
    if (tell_now) DeliverReadsDone();
  }
  Release();
}

void StreamRpc::Write(grpc::ByteBuffer message, std::function<void()> written) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closing_ || !writable_.load()) return;
  writes_.emplace_back(std::move(message), std::move(written));
  if (!writing_) StartWriteLocked();
}

void StreamRpc::StartWriteLocked() {
  writing_ = true;
  references_.fetch_add(1);
  stream_.Write(writes_.front().first, &write_done_);
}

void StreamRpc::WriteDone(bool ok) {
  std::function<void()> written;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    writing_ = false;
    if (ok) {
      written = std::move(writes_.front().second);
      writes_.pop_front();
    } else {
      writable_ = false;
      writes_.clear();
    }
    if (!writes_.empty()) {
      StartWriteLocked();
    } else if (closing_ && !finish_started_) {
      StartFinishLocked();
    }
    if (read_paused_ && writes_.size() <= kMaxQueuedWrites && !closing_) {
      read_paused_ = false;
      StartReadLocked();
    }
  }
  if (written) written();
  Release();
}

void StreamRpc::Close(const grpc::Status& status) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (closing_) return;
  closing_ = status;
  reads_done_told_ = true;  // the handler is done: nothing more is told
  if (!writing_) StartFinishLocked();
}

void StreamRpc::StartFinishLocked() {
  finish_started_ = true;
  stream_.Finish(*closing_, &finished_);
}

void StreamRpc::Done(bool /*ok*/) {
  cancelled_->store(context_.IsCancelled());
  bool tell = false;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
    tell = reads_ended_;
    if (waiting_for_done_) done_wait_.Cancel();  // it comes back at once, not ok
  }
  if (tell) DeliverReadsDone();
  Release();
}

void StreamRpc::DoneWaitOver(bool /*ok*/) {
  DeliverReadsDone();
  Release();
}

void StreamRpc::DeliverReadsDone() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (reads_done_told_) return;
    reads_done_told_ = true;
  }
  handler_->OnReadsDone();
}

void StreamRpc::Finished(bool /*ok*/) { Release(); }

void StreamRpc::Release() {
  if (references_.fetch_sub(1) == 1) delete this;
}

}  // namespace palletdock::server
