// The work pool and the event loop on a completion queue of a real
// (portless) gRPC server: the wake-ups, the bound and the drain that the
// server relies on, and that the loop takes events however busy the workers
// are, checked without calls (the loopback tests cover the calls).
#include "server/work_pool.h"

#include <grpcpp/alarm.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/completion_event.h"
#include "server/event_loop.h"
#include "server/health_service.h"
#include "server/metrics_sink.h"

namespace palletdock::server {
namespace {

// A gRPC server with no port (and no service but `service`, if given),
// whose completion queue an event loop of one thread takes, beside a pool,
// as palletdockd has them.
class PoolOnServer {
 public:
  PoolOnServer(int threads, int capacity, ExpensiveLane lane = {}, grpc::Service* service = nullptr)
      : pool_(threads, capacity, &metrics_, lane) {
    grpc::ServerBuilder builder;
    if (service != nullptr) builder.RegisterService(service);
    std::unique_ptr<grpc::ServerCompletionQueue> queue = builder.AddCompletionQueue();
    server_ = builder.BuildAndStart();
    pool_.Start();
    loop_.Start(std::move(queue));
  }
  ~PoolOnServer() { Stop(); }
  WorkPool& pool() { return pool_; }
  // The loop's completion queue (events for it stand in for calls).
  grpc::ServerCompletionQueue* queue() { return loop_.queue(); }
  // A channel to the server's services.
  std::shared_ptr<grpc::Channel> channel() { return server_->InProcessChannel({}); }
  void Stop() {
    if (!server_) return;
    server_->Shutdown();
    server_->Wait();
    pool_.Stop();
    loop_.Stop();
    server_.reset();
  }

 private:
  NullMetricsSink metrics_;
  WorkPool pool_;
  EventLoop loop_{1};
  std::unique_ptr<grpc::Server> server_;
};

bool WaitFor(const std::atomic<int>& value, int expected) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (value.load() != expected) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

// Holds the tasks it makes until it opens; it opens when destroyed too, so a
// failed assertion cannot leave a worker waiting forever.
class Gate {
 public:
  ~Gate() { Open(); }
  void Open() {
    std::call_once(opened_, [this] { release_.set_value(); });
  }
  // A task that counts itself in `started`, then waits for the gate.
  std::function<void()> HeldTask(std::atomic<int>* started) {
    return [started, released = released_] {
      ++*started;
      released.wait();
    };
  }

 private:
  std::promise<void> release_;
  std::shared_future<void> released_ = release_.get_future().share();
  std::once_flag opened_;
};

// Gives a one-worker pool a task held by `gate` (submitted from a thread
// that is not a worker: queued, and the idle worker wakes for it); true once
// it runs.
bool OccupyTheWorker(WorkPool& pool, Gate& gate) {
  auto started = std::make_shared<std::atomic<int>>(0);
  // The task keeps the counter alive: it may start after a wait that failed.
  return pool.TrySubmit([started, held = gate.HeldTask(started.get())] { held(); }) &&
         WaitFor(*started, 1);
}

TEST(WorkPoolTest, QueuedTaskWakesAnIdleWorkerAndAFullQueueRefusesAtOnce) {
  PoolOnServer server(/*threads=*/1, /*capacity=*/2);
  Gate gate;
  std::atomic<int> finished{0};
  ASSERT_TRUE(OccupyTheWorker(server.pool(), gate));
  // The one worker is busy: two tasks wait, the third is refused now.
  EXPECT_TRUE(server.pool().TrySubmit([&] { ++finished; }));
  EXPECT_TRUE(server.pool().TrySubmit([&] { ++finished; }));
  bool refused_ran = false;
  EXPECT_FALSE(server.pool().TrySubmit([&] { refused_ran = true; }));
  EXPECT_EQ(finished.load(), 0);
  gate.Open();
  EXPECT_TRUE(WaitFor(finished, 2));
  server.Stop();
  EXPECT_FALSE(refused_ran);
}

TEST(WorkPoolTest, WorkersWokenOneEachRunTasksSideBySide) {
  PoolOnServer server(/*threads=*/2, /*capacity=*/4);
  Gate gate;
  std::atomic<int> running{0};
  for (int i = 0; i < 2; ++i) ASSERT_TRUE(server.pool().TrySubmit(gate.HeldTask(&running)));
  // Both run at once: each task woke a worker of its own.
  EXPECT_TRUE(WaitFor(running, 2));
}

// An event on the pool's queue, as a call's arrival is: runs `handle` on
// the thread that takes it.
class TestEvent final : public CompletionEvent {
 public:
  explicit TestEvent(std::function<void()> handle) : handle_(std::move(handle)) {}
  void Complete(bool ok) override {
    if (ok) handle_();
    delete this;
  }
  grpc::Alarm alarm;

 private:
  std::function<void()> handle_;
};

// What replaced the workers' looks at the queue (issue 27): an event (a
// call's arrival, its cancel) is taken by the event loop while every worker
// is busy, not when a task ends, so a cancel's flag rises at once.
TEST(WorkPoolTest, TheLoopTakesEventsWhileEveryWorkerIsBusy) {
  PoolOnServer server(/*threads=*/1, /*capacity=*/4);
  Gate gate;
  ASSERT_TRUE(OccupyTheWorker(server.pool(), gate));
  std::atomic<int> queued_ran{0};
  ASSERT_TRUE(server.pool().TrySubmit([&] { ++queued_ran; }));
  std::atomic<int> handled{0};
  auto* arrival = new TestEvent([&] { ++handled; });
  arrival->alarm.Set(server.queue(), std::chrono::system_clock::now(), arrival);
  EXPECT_TRUE(WaitFor(handled, 1)) << "the event waited for the busy worker";
  // The one worker is still held: the task queued before still waits.
  EXPECT_EQ(queued_ran.load(), 0);
  gate.Open();
  EXPECT_TRUE(WaitFor(queued_ran, 1));
}

// Issue 15's isolation, as an order of events rather than a timing: while
// one client's expensive work runs (held as long as the test likes), more
// of it waits in the expensive lane's own queue, and cheap work of another
// client runs on every worker, side by side, and ends first.
TEST(WorkPoolTest, ExpensiveWorkHoldsNoWorkerSoAnotherClientsCheapWorkRunsFirst) {
  PoolOnServer server(/*threads=*/2, /*capacity=*/4, ExpensiveLane{/*threads=*/1, /*capacity=*/2});
  Gate expensive_gate;
  std::atomic<int> expensive_started{0};
  const WorkClass expensive{"client-a", true};
  ASSERT_TRUE(server.pool().TrySubmit(expensive_gate.HeldTask(&expensive_started), expensive));
  ASSERT_TRUE(WaitFor(expensive_started, 1));
  // Two more wait for the lane (its one thread is busy), a fourth is refused.
  ASSERT_TRUE(server.pool().TrySubmit(expensive_gate.HeldTask(&expensive_started), expensive));
  ASSERT_TRUE(server.pool().TrySubmit(expensive_gate.HeldTask(&expensive_started), expensive));
  bool refused_ran = false;
  EXPECT_FALSE(server.pool().TrySubmit([&] { refused_ran = true; }, expensive));

  // Another client's cheap tasks: both workers take one at once.
  Gate cheap_gate;
  std::atomic<int> cheap_running{0};
  const WorkClass cheap{"client-b", false};
  ASSERT_TRUE(server.pool().TrySubmit(cheap_gate.HeldTask(&cheap_running), cheap));
  ASSERT_TRUE(server.pool().TrySubmit(cheap_gate.HeldTask(&cheap_running), cheap));
  EXPECT_TRUE(WaitFor(cheap_running, 2)) << "a worker is held by expensive work";
  std::atomic<int> cheap_finished{0};
  cheap_gate.Open();
  ASSERT_TRUE(server.pool().TrySubmit([&] { ++cheap_finished; }, cheap));
  EXPECT_TRUE(WaitFor(cheap_finished, 1));
  // All of it while the first expensive task still ran and the others waited.
  EXPECT_EQ(expensive_started.load(), 1);

  expensive_gate.Open();
  EXPECT_TRUE(WaitFor(expensive_started, 3));
  server.Stop();
  EXPECT_FALSE(refused_ran);
}

// A large Localize is parsed on the lane, and the localization it then asks
// for runs there at once instead of waiting behind itself.
TEST(WorkPoolTest, ExpensiveWorkAskedForOnTheLaneRunsThereAtOnce) {
  PoolOnServer server(/*threads=*/1, /*capacity=*/1, ExpensiveLane{1, 1});
  std::atomic<int> finished{0};
  std::atomic<bool> inner_ran_inline{false};
  ASSERT_TRUE(server.pool().TrySubmit(
      [&] {
        const std::thread::id outer = std::this_thread::get_id();
        std::thread::id inner;
        const bool accepted =
            server.pool().TrySubmit([&] { inner = std::this_thread::get_id(); }, {"a", true});
        inner_ran_inline = accepted && inner == outer;
        ++finished;
      },
      {"a", true}));
  ASSERT_TRUE(WaitFor(finished, 1));
  EXPECT_TRUE(inner_ran_inline.load());
}

TEST(WorkPoolTest, WaitingTasksAreTakenInTurnPerClient) {
  PoolOnServer server(/*threads=*/1, /*capacity=*/8);
  Gate gate;
  ASSERT_TRUE(OccupyTheWorker(server.pool(), gate));
  std::mutex mutex;
  std::vector<std::string> order;
  std::atomic<int> finished{0};
  auto task = [&](const std::string& name) {
    return [&, name] {
      {
        std::lock_guard<std::mutex> lock(mutex);
        order.push_back(name);
      }
      ++finished;
    };
  };
  // Client a queues a burst, then b and c one call each.
  for (const char* name : {"a1", "a2", "a3"})
    ASSERT_TRUE(server.pool().TrySubmit(task(name), {"a"}));
  ASSERT_TRUE(server.pool().TrySubmit(task("b1"), {"b"}));
  ASSERT_TRUE(server.pool().TrySubmit(task("c1"), {"c"}));
  gate.Open();
  ASSERT_TRUE(WaitFor(finished, 5));
  std::lock_guard<std::mutex> lock(mutex);
  // b and c wait behind one of a's tasks, not behind its whole burst.
  EXPECT_EQ(order, (std::vector<std::string>{"a1", "b1", "c1", "a2", "a3"}));
}

// Health is served by gRPC's synchronous threads, never by the pool: it
// answers while every worker and the expensive lane are held.
TEST(WorkPoolTest, HealthAnswersWhileEveryWorkerAndTheExpensiveLaneAreHeld) {
  HealthService health;
  health.SetServing(true);
  PoolOnServer server(/*threads=*/2, /*capacity=*/4, ExpensiveLane{1, 1}, &health);
  Gate gate;
  std::atomic<int> started{0};
  ASSERT_TRUE(server.pool().TrySubmit(gate.HeldTask(&started), {"x", true}));
  ASSERT_TRUE(server.pool().TrySubmit(gate.HeldTask(&started), {"y"}));
  ASSERT_TRUE(server.pool().TrySubmit(gate.HeldTask(&started), {"z"}));
  ASSERT_TRUE(WaitFor(started, 3));
  auto stub = grpc::health::v1::Health::NewStub(server.channel());
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = stub->Check(&context, request, &response);
  EXPECT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
  gate.Open();
  health.Shutdown();
}

TEST(WorkPoolTest, StopRunsTheQueuedTasksAndThenRefusesNewOnes) {
  PoolOnServer server(/*threads=*/1, /*capacity=*/8);
  Gate gate;
  std::atomic<int> finished{0};
  ASSERT_TRUE(OccupyTheWorker(server.pool(), gate));
  for (int i = 0; i < 5; ++i) ASSERT_TRUE(server.pool().TrySubmit([&] { ++finished; }));
  std::thread opener([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    gate.Open();
  });
  server.Stop();  // returns only once the queue is run
  opener.join();
  EXPECT_EQ(finished.load(), 5);
  EXPECT_FALSE(server.pool().TrySubmit([] {}));
}

}  // namespace
}  // namespace palletdock::server
