#ifndef PALLETDOCK_CLIENT_PALLETCTL_DOCKING_PLOT_H_
#define PALLETDOCK_CLIENT_PALLETCTL_DOCKING_PLOT_H_

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/common/status.h"
#include "core/geometry/pose2d.h"
#include "core/model/model_outline.h"

namespace palletdock::palletctl {

// What a docking picture shows (simulate-dock --plot, dock --simulate
// --plot): a map like the paper's Fig. 11 above the following error over the
// path like its Fig. 12. Positions in metres in `frame`.
struct DockingPlot {
  std::string title;
  std::string frame;                       // names the map's frame in its axis label
  std::vector<Eigen::Vector2d> planned;    // the planned path
  std::vector<Eigen::Vector2d> driven;     // the true path driven
  std::vector<Eigen::Vector2d> estimated;  // the controller's estimate, if known
  std::vector<BlockOutline> pallet;        // the true pallet's blocks
  std::optional<Eigen::Vector2d> start;
  std::optional<Pose2d> goal;  // the docking goal posture
  // (s, lateral error): s in m along the planned path, the error in m.
  std::vector<Eigen::Vector2d> following_error;
  std::string following_error_label;  // what the error is ("true lateral error")
  double path_length = 0.0;           // m
};

// Whether `path` ends in .png (any case): --plot files are PNG only.
bool HasPngSuffix(const std::string& path);

// Draws `plot` as a PNG: a full legend and both panels' axes labelled with
// their units. Errors name the file.
Status WriteDockingPlot(const std::string& png_path, const DockingPlot& plot);

}  // namespace palletdock::palletctl

#endif  // PALLETDOCK_CLIENT_PALLETCTL_DOCKING_PLOT_H_
