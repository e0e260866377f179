#ifndef PALLETDOCK_SERVER_STREAM_RPC_H_
#define PALLETDOCK_SERVER_STREAM_RPC_H_

#include <grpcpp/alarm.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/support/async_stream.h>

#include <atomic>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <utility>

#include "server/call_ledger.h"
#include "server/completion_event.h"
#include "server/rpc_call.h"

namespace palletdock::server {

// One bidirectional stream on gRPC's async API (raw bytes; the handler
// parses), every event of it on the event loop's queue. One read is
// outstanding at a time, and the handler is given each message on the loop
// thread that took it, so a handler's callbacks never overlap. Writes are
// queued and go out one at a time in order. While more than
// kMaxQueuedWrites wait (a client that does not read), no more is read: the
// stream stalls as a synchronous one would, and the idle timeout sees it.
// The call deletes itself once its status has left, every read and write
// has come back and gRPC reports it done.
class StreamRpc final : public RpcCall {
 public:
  using Stream = grpc::ServerAsyncReaderWriter<grpc::ByteBuffer, grpc::ByteBuffer>;
  using RequestFn =
      std::function<void(grpc::ServerContext*, Stream*, grpc::ServerCompletionQueue*, void* tag)>;
  using HandlerFactory = std::function<std::unique_ptr<RpcReceiver>(RpcCall*)>;
  struct Method {
    RequestFn request;
    HandlerFactory make_handler;
    CallLedger* ledger = nullptr;
    grpc::ServerCompletionQueue* queue = nullptr;
  };

  static constexpr size_t kMaxQueuedWrites = 32;

  // As UnaryRpc::Await.
  static void Await(const Method* method);

  StreamRpc(const StreamRpc&) = delete;
  StreamRpc& operator=(const StreamRpc&) = delete;

  grpc::ServerContext* context() override { return &context_; }
  std::shared_ptr<const std::atomic<bool>> cancelled() const override { return cancelled_; }
  void Write(grpc::ByteBuffer message, std::function<void()> written) override;
  bool writable() const override { return writable_.load(); }
  void Close(const grpc::Status& status) override;

 private:
  // How long a failed read waits for the done event before it is taken for
  // the client closing its side: with the async API a cancel is known only
  // from the done event, which a broken stream's failed read comes with
  // (within microseconds, as both are one event of gRPC's transport).
  static constexpr auto kDoneWait = std::chrono::milliseconds(250);

  explicit StreamRpc(const Method* method);
  ~StreamRpc() override;

  void Arrived(bool ok);
  void ReadDone(bool ok);
  void WriteDone(bool ok);
  void Done(bool ok);
  void DoneWaitOver(bool ok);
  void Finished(bool ok);

  // mutex_ held for the *Locked ones.
  void StartReadLocked();
  void StartWriteLocked();
  void StartFinishLocked();
  // Tells the handler that the reads ended, once, unless it closed already.
  void DeliverReadsDone();
  void Release();

  const Method* method_;
  std::shared_ptr<std::atomic<bool>> cancelled_ = std::make_shared<std::atomic<bool>>(false);
  std::atomic<bool> writable_{true};
  grpc::ServerContext context_;
  Stream stream_{&context_};
  std::unique_ptr<RpcReceiver> handler_;
  grpc::ByteBuffer read_;
  grpc::Alarm done_wait_;

  std::mutex mutex_;
  std::deque<std::pair<grpc::ByteBuffer, std::function<void()>>> writes_;  // [0] in flight
  bool writing_ = false;
  bool read_paused_ = false;             // too many writes waiting
  bool reads_ended_ = false;             // a read failed
  bool reads_done_told_ = false;         // OnReadsDone delivered (or no longer due)
  bool done_ = false;                    // the done event came
  bool waiting_for_done_ = false;        // done_wait_ is set
  std::optional<grpc::Status> closing_;  // Close was asked
  bool finish_started_ = false;

  MemberEvent<StreamRpc> arrived_{this, &StreamRpc::Arrived};
  MemberEvent<StreamRpc> read_done_{this, &StreamRpc::ReadDone};
  MemberEvent<StreamRpc> write_done_{this, &StreamRpc::WriteDone};
  MemberEvent<StreamRpc> done_event_{this, &StreamRpc::Done};
  MemberEvent<StreamRpc> done_wait_over_{this, &StreamRpc::DoneWaitOver};
  MemberEvent<StreamRpc> finished_{this, &StreamRpc::Finished};
  // The arrival's event while it is handled, the done event, the status's
  // (from the arrival until it has left), and each read, write and alarm
  // until it comes back.
  std::atomic<int> references_{3};
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_STREAM_RPC_H_
