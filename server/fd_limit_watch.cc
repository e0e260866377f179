#include "server/fd_limit_watch.h"

#include <dirent.h>
#include <sys/resource.h>

#include <chrono>
#include <string>

#include "server/log.h"

namespace palletdock::server {
namespace {

// Descriptors open now: the entries of /proc/self/fd, less the listing's
// own. `dir` stays open: at the limit a new opendir would fail.
int OpenDescriptors(DIR* dir) {
  if (dir == nullptr) return -1;
  rewinddir(dir);
  int count = 0;
  while (const dirent* entry = readdir(dir))
    if (entry->d_name[0] != '.') ++count;
  return count - 1;
}

}  // namespace

FdLimitWatch::FdLimitWatch() {
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) == 0 && limit.rlim_cur < limit.rlim_max) {
    const rlim_t before = limit.rlim_cur;
    // Every connection is a descriptor; the default soft limit (1024) is
    // the hard limit's leftover from select() days.
    limit.rlim_cur = limit.rlim_max == RLIM_INFINITY ? 1 << 20 : limit.rlim_max;
    if (setrlimit(RLIMIT_NOFILE, &limit) == 0)
      LogEvent("fd_limit_raised",
               {{"from", std::to_string(before)}, {"to", std::to_string(limit.rlim_cur)}});
  }
  thread_ = std::thread([this] { Run(); });
}

FdLimitWatch::~FdLimitWatch() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  stop_.notify_all();
  thread_.join();
}

void FdLimitWatch::Run() {
  bool near_limit = false;
  DIR* dir = opendir("/proc/self/fd");
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stop_.wait_for(lock, std::chrono::seconds(1), [this] { return stopping_; })) {
    rlimit limit{};
    const int open = OpenDescriptors(dir);
    if (open < 0 || getrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY)
      continue;
    const double used = static_cast<double>(open) / static_cast<double>(limit.rlim_cur);
    if (!near_limit && used >= 0.9) {
      near_limit = true;
      LogEvent("fd_limit",
               {{"open", std::to_string(open)},
                {"limit", std::to_string(limit.rlim_cur)},
                {"hint",
                 "near the open-file limit: new gRPC and metrics connections fail to be "
                 "accepted; raise it (ulimit -n, systemd LimitNOFILE) or find the client "
                 "holding connections"}});
    } else if (near_limit && used < 0.8) {
      near_limit = false;
      LogEvent("fd_limit_ok",
               {{"open", std::to_string(open)}, {"limit", std::to_string(limit.rlim_cur)}});
    }
  }
  if (dir != nullptr) closedir(dir);
}

}  // namespace palletdock::server
