#ifndef PALLETDOCK_SERVER_FAIR_QUEUE_H_
#define PALLETDOCK_SERVER_FAIR_QUEUE_H_

#include <cstddef>
#include <deque>
#include <functional>
#include <list>
#include <string>
#include <unordered_map>

namespace palletdock::server {

// Tasks waiting for a thread, taken in turn per client: each client's tasks
// in the order they came, the clients round robin. One client that queues
// many calls so delays another client's call by at most one of its own,
// not by all of them (FIFO would put the other truck behind the whole
// burst). Not thread-safe: the work pool's lock guards it.
class FairQueue {
 public:
  void Push(const std::string& client, std::function<void()> task);
  // The next task: the oldest of the client whose turn it is; false when
  // nothing waits.
  bool Pop(std::function<void()>* task);

  size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }

  // Every task in turn order, emptying the queue (for a pool that stops).
  std::deque<std::function<void()>> TakeAll();

 private:
  std::list<std::string> turns_;  // clients with waiting tasks, next first
  std::unordered_map<std::string, std::deque<std::function<void()>>> waiting_;
  size_t size_ = 0;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_FAIR_QUEUE_H_
