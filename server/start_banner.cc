#include "server/start_banner.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

namespace palletdock::server {
namespace {

namespace fs = std::filesystem;

std::string HostOf(const std::string& address) {
  const size_t colon = address.rfind(':');
  std::string host = colon == std::string::npos ? address : address.substr(0, colon);
  // A wildcard address is reached on this machine as localhost.
  if (host.empty() || host == "0.0.0.0") return "127.0.0.1";
  if (host == "[::]") return "[::1]";
  return host;
}

bool OnPath(const fs::path& directory) {
  const char* path = std::getenv("PATH");
  if (path == nullptr) return false;
  std::error_code error;
  const std::string list = path;
  for (size_t at = 0; at <= list.size();) {
    const size_t colon = std::min(list.find(':', at), list.size());
    const std::string entry = list.substr(at, colon - at);
    if (!entry.empty() && fs::equivalent(entry, directory, error)) return true;
    at = colon + 1;
  }
  return false;
}

}  // namespace

std::string PalletctlCommand() {
  std::error_code error;
  const fs::path self = fs::read_symlink("/proc/self/exe", error);
  if (error) return "palletctl";
  const fs::path directory = self.parent_path();
  for (const fs::path& candidate :
       {directory / "palletctl", directory.parent_path() / "client" / "palletctl"}) {
    if (access(candidate.c_str(), X_OK) != 0) continue;
    if (OnPath(candidate.parent_path())) return "palletctl";
    const fs::path here = fs::current_path(error);
    if (!error) {
      const fs::path relative = fs::relative(candidate, here, error);
      if (!error && !relative.empty() && *relative.begin() != "..")
        return (fs::path(".") / relative).string();
    }
    return candidate.string();
  }
  return "palletctl";
}

std::string StartBanner(const std::string& address, const std::string& metrics, int metrics_port,
                        bool fleet_page, const std::string& palletctl) {
  std::string banner = "palletdockd listening on " + address;
  if (metrics_port > 0)
    banner += ", metrics on port " + std::to_string(metrics_port) + " (/metrics)";
  banner += "\n";
  if (metrics_port > 0 && fleet_page)
    banner += "fleet page: http://" + HostOf(metrics) + ":" + std::to_string(metrics_port) + "/\n";
  banner += "call it with: " + palletctl + " localize --server " + address + " REQUEST.json | " +
            palletctl + " plan --server " + address + " --pallet x,y,theta | " + palletctl +
            " dock --server " + address + " --simulate\n";
  return banner;
}

}  // namespace palletdock::server
