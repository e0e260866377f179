#include "server/fair_queue.h"

#include <utility>

namespace palletdock::server {

void FairQueue::Push(const std::string& client, std::function<void()> task) {
  std::deque<std::function<void()>>& tasks = waiting_[client];
  // A client without waiting tasks takes the last turn: it has not been
  // served since its last task left, so it comes after those waiting now.
  if (tasks.empty()) turns_.push_back(client);
  tasks.push_back(std::move(task));
  ++size_;
}

bool FairQueue::Pop(std::function<void()>* task) {
  if (turns_.empty()) return false;
  const std::string client = std::move(turns_.front());
  turns_.pop_front();
  auto it = waiting_.find(client);
  *task = std::move(it->second.front());
  it->second.pop_front();
  --size_;
  if (it->second.empty())
    waiting_.erase(it);
  else
    turns_.push_back(client);
  return true;
}

std::deque<std::function<void()>> FairQueue::TakeAll() {
  std::deque<std::function<void()>> all;
  std::function<void()> task;
  while (Pop(&task)) all.push_back(std::move(task));
  return all;
}

}  // namespace palletdock::server
