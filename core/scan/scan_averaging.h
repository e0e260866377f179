#ifndef PALLETDOCK_CORE_SCAN_SCAN_AVERAGING_H_
#define PALLETDOCK_CORE_SCAN_SCAN_AVERAGING_H_

#include <vector>

#include "core/common/status.h"
#include "core/scan/laser_scan.h"

namespace palletdock {

// Several scans from a standing truck fused beam by beam (the paper: "averaging
// (20 scans) for random noise reduction").
struct AveragedScan {
  BeamGeometry geometry;
  std::vector<double> ranges;     // NaN where the beam does not count
  std::vector<int> return_count;  // how many scans' returns went into ranges[i]
  // Beams whose return a point filter removed (empty when none was applied):
  // not a no-return but unknown, since something was there...
  std::vector<bool> filtered;
  // ...at this range (NaN for beams not filtered; empty with `filtered`):
  // something beyond where a pose puts the pallet still contradicts it.
  std::vector<double> removed_ranges;
  int scan_count = 0;

  bool IsReturn(int i) const { return return_count[i] > 0; }
  bool IsFiltered(int i) const { return !filtered.empty() && filtered[i]; }
};

struct ScanAveragingOptions {
  // Returns farther than this from the beam's median are left out of its mean:
  // a mixed pixel on a depth edge flickers between surfaces decimetres apart,
  // and averaging those would put a point where no surface is.
  double outlier_gate = 0.05;

  bool IsValid(std::string* error) const;
};

// Averages scans that ValidateScanSet has passed (it checks only that there
// are scans and that they have the same number of beams, what the averaging
// needs to stay within them). A beam counts when more than
// half the scans returned it; its range is then the mean of the returns within
// `outlier_gate` of their median.
StatusOr<AveragedScan> AverageScans(const std::vector<LaserScan>& scans,
                                    const ScanAveragingOptions& options = {});

}  // namespace palletdock

#endif  // PALLETDOCK_CORE_SCAN_SCAN_AVERAGING_H_
