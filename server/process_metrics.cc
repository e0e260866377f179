#include "server/process_metrics.h"

#include <dirent.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>

namespace palletdock::server {
namespace {

prometheus::MetricFamily Single(const std::string& name, const std::string& help,
                                prometheus::MetricType type, double value) {
  prometheus::MetricFamily family;
  family.name = name;
  family.help = help;
  family.type = type;
  prometheus::ClientMetric metric;
  if (type == prometheus::MetricType::Counter)
    metric.counter.value = value;
  else
    metric.gauge.value = value;
  family.metric.push_back(metric);
  return family;
}

double Seconds(const timeval& t) { return t.tv_sec + t.tv_usec * 1e-6; }

// Open descriptors: the entries of /proc/self/fd, less the one listing it.
int OpenFileDescriptors() {
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return -1;
  int count = 0;
  while (const dirent* entry = readdir(dir))
    if (entry->d_name[0] != '.') ++count;
  closedir(dir);
  return count - 1;
}

// When the process started, in seconds since the epoch: its start in clock
// ticks after boot (/proc/self/stat, field 22) plus the boot time
// (/proc/stat btime). Now, where the kernel does not say.
double ProcessStartTime() {
  const double now =
      std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  std::ifstream stat_file("/proc/self/stat");
  std::string stat((std::istreambuf_iterator<char>(stat_file)), std::istreambuf_iterator<char>());
  // The command name (field 2) may hold spaces and parentheses: count the
  // fields after its closing one, which is field 3 ("state").
  const size_t name_end = stat.rfind(')');
  if (name_end == std::string::npos) return now;
  std::istringstream fields(stat.substr(name_end + 1));
  std::string field;
  for (int i = 3; i <= 22 && fields >> field; ++i) {
    if (i < 22) continue;
    std::ifstream system_stat("/proc/stat");
    std::string key;
    double boot_time = 0.0;
    while (system_stat >> key)
      if (key == "btime" && system_stat >> boot_time) break;
    const double ticks = static_cast<double>(sysconf(_SC_CLK_TCK));
    if (boot_time <= 0.0 || ticks <= 0.0) return now;
    return boot_time + std::stod(field) / ticks;
  }
  return now;
}

}  // namespace

ProcessMetrics::ProcessMetrics() : start_time_seconds_(ProcessStartTime()) {}

std::vector<prometheus::MetricFamily> ProcessMetrics::Collect() const {
  using prometheus::MetricType;
  std::vector<prometheus::MetricFamily> families;
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0)
    families.push_back(
        Single("process_cpu_seconds_total", "Total user and system CPU time spent in seconds.",
               MetricType::Counter, Seconds(usage.ru_utime) + Seconds(usage.ru_stime)));
  // /proc/self/statm: sizes in pages, virtual first, resident second.
  std::ifstream statm("/proc/self/statm");
  double virtual_pages = 0.0, resident_pages = 0.0;
  if (statm >> virtual_pages >> resident_pages) {
    const double page = static_cast<double>(sysconf(_SC_PAGESIZE));
    families.push_back(Single("process_virtual_memory_bytes", "Virtual memory size in bytes.",
                              MetricType::Gauge, virtual_pages * page));
    families.push_back(Single("process_resident_memory_bytes", "Resident memory size in bytes.",
                              MetricType::Gauge, resident_pages * page));
  }
  if (const int fds = OpenFileDescriptors(); fds >= 0)
    families.push_back(
        Single("process_open_fds", "Number of open file descriptors.", MetricType::Gauge, fds));
  rlimit files{};
  if (getrlimit(RLIMIT_NOFILE, &files) == 0)
    families.push_back(Single("process_max_fds", "Maximum number of open file descriptors.",
                              MetricType::Gauge, static_cast<double>(files.rlim_cur)));
  families.push_back(Single("process_start_time_seconds",
                            "Start time of the process since unix epoch in seconds.",
                            MetricType::Gauge, start_time_seconds_));
  return families;
}

}  // namespace palletdock::server
