#include "core/scan/scan_averaging.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace palletdock {

bool ScanAveragingOptions::IsValid(std::string* error) const {
  if (!(outlier_gate > 0.0 && std::isfinite(outlier_gate))) {
    if (error) *error = "outlier_gate: must be positive";
    return false;
  }
  return true;
}

StatusOr<AveragedScan> AverageScans(const std::vector<LaserScan>& scans,
                                    const ScanAveragingOptions& options) {
  // Only what the loop below needs to stay within the scans: their values
  // were checked where they entered (ValidateScanSet).
  if (scans.empty()) return Status::InvalidArgument("scans: none to average");
  const LaserScan& first = scans.front();
  const int beam_count = static_cast<int>(first.ranges.size());
  for (const LaserScan& scan : scans) {
    if (static_cast<int>(scan.ranges.size()) != beam_count)
      return Status::InvalidArgument(
          "scans: to average, every scan needs as many beams as the first");
  }
  std::string error;
  if (!options.IsValid(&error)) return Status::InvalidArgument(error);

  const int scan_count = static_cast<int>(scans.size());
  AveragedScan out;
  out.geometry = first.Geometry();
  out.scan_count = scan_count;
  out.ranges.assign(beam_count, std::numeric_limits<double>::quiet_NaN());
  out.return_count.assign(beam_count, 0);

  std::vector<double> returns;
  returns.reserve(scan_count);
  for (int i = 0; i < beam_count; ++i) {
    returns.clear();
    for (const LaserScan& scan : scans) {
      if (scan.IsReturn(i)) returns.push_back(scan.ranges[i]);
    }
    if (2 * static_cast<int>(returns.size()) <= scan_count) continue;
    const size_t mid = returns.size() / 2;
    std::nth_element(returns.begin(), returns.begin() + mid, returns.end());
    const double median = returns[mid];
    double sum = 0.0;
    int used = 0;
    for (const double r : returns) {
      if (std::abs(r - median) <= options.outlier_gate) {
        sum += r;
        ++used;
      }
    }
    // The median itself always passes the gate, so used >= 1.
    out.ranges[i] = sum / used;
    out.return_count[i] = used;
  }
  return out;
}

}  // namespace palletdock
