#ifndef PALLETDOCK_SERVER_FD_LIMIT_WATCH_H_
#define PALLETDOCK_SERVER_FD_LIMIT_WATCH_H_

#include <condition_variable>
#include <mutex>
#include <thread>

namespace palletdock::server {

// At the open-file limit accept() fails for gRPC and the metrics listener
// alike and nothing says why: this raises the soft limit to the hard one at
// start (as far as the hard limit lets it), then looks once a second and
// logs one line when the open descriptors reach 90 % of the limit
// ("event=fd_limit open=232 limit=256 hint=...") and one when they are back
// under 80 %.
class FdLimitWatch {
 public:
  FdLimitWatch();
  ~FdLimitWatch();

  FdLimitWatch(const FdLimitWatch&) = delete;
  FdLimitWatch& operator=(const FdLimitWatch&) = delete;

 private:
  void Run();

  std::mutex mutex_;
  std::condition_variable stop_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace palletdock::server

#endif  // PALLETDOCK_SERVER_FD_LIMIT_WATCH_H_
