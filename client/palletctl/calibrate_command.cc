// palletctl calibrate: camera intrinsics from chessboard images, and the
// LIDAR-camera extrinsics after Zhang & Pless (2004) from image + scan pairs.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <vector>

#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "core/geometry/angle.h"
#include "core/vision/chessboard.h"
#include "core/vision/extrinsic_calibration.h"
#include "core/vision/intrinsic_calibration.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/request_files.h"

namespace palletdock::palletctl {
namespace {

// The command line of `palletctl calibrate intrinsics|extrinsics`.
CommandSpec CalibrateSpec() {
  return {
      "calibrate",
      "usage: palletctl calibrate intrinsics --board CxR --square M --out FILE IMAGE...\n"
      "       palletctl calibrate extrinsics --intrinsics FILE --pairs DIR --window-deg MIN,MAX\n"
      "                                      --board CxR --square M --out FILE\n"
      "       palletctl calibrate colour --calib FILE --out FILE REQUEST.json...\n"
      "                                  (see palletctl calibrate colour --help)\n"
      "\n"
      "intrinsics: finds the chessboard in each image (images where it is not found\n"
      "are named and left out), calibrates the camera (OpenCV) and writes a\n"
      "calibration file (docs/formats.md) with identity extrinsics; prints the\n"
      "reprojection RMS.\n"
      "extrinsics: for each DIR/STEM.png (or .jpg) with a DIR/STEM.json holding the\n"
      "scans taken at the same time (a localize request file), the board plane from\n"
      "the image (PnP) and the board's returns within the bearing window; then the\n"
      "closed-form estimate and the Ceres refinement. Writes the intrinsics file's\n"
      "camera with the extrinsics, their RMS and covariance.\n"
      "colour: fits the colour filter's pallet colour model (docs/formats.md, \"Colour\n"
      "model\") to images of the site's own pallets and writes it for localize\n"
      "--colour-model and palletdockd's vision.colour_model_file; its flags are in\n"
      "palletctl calibrate colour --help.\n"
      "\n",
      {
          {"board", "CxR",
           "INNER corners per row and column, a count (e.g. 9x6 for a board of 10x7 squares)"},
          {"square", "M", "square side, metres (e.g. 0.025)"},
          {"window-deg", "A,B", "bearings (degrees, LIDAR frame) between which the board stands"},
          {"intrinsics", "FILE",
           "extrinsics: the calibration file (JSON, docs/formats.md) of `calibrate intrinsics`"},
          {"pairs", "DIR", "extrinsics: the folder of STEM.png (or .jpg) + STEM.json pairs"},
          {"out", "FILE", "calibration file to write (JSON, docs/formats.md)"},
      },
      "\n"
      "Exit status: 0 when the calibration was written, 2 for bad input, 1 when the\n"
      "file could not be written.\n"};
}

int BadInput(const std::string& message) {
  std::fprintf(stderr, "palletctl calibrate: %s\n", message.c_str());
  return kExitBadInput;
}

StatusOr<ChessboardSpec> BoardFromFlags(const CommandLine& flags) {
  const auto size = flags.Value("board");
  if (!size) return Status::InvalidArgument("--board is required (e.g. --board 9x6)");
  StatusOr<ChessboardSpec> board = ParseBoardSize(*size, "--board");
  if (!board.ok()) return board.status();
  if (!flags.Has("square")) return Status::InvalidArgument("--square is required (metres)");
  const StatusOr<double> square = flags.Double("square", 0.0);
  if (!square.ok()) return square.status();
  board->square = *square;
  if (std::string error; !board->IsValid(&error))
    return Status::InvalidArgument("--square: " + error);
  return board;
}

int Write(const std::string& path, const CameraCalibration& calibration) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << CalibrationToJson(calibration) << "\n";
  if (!file) {
    std::fprintf(stderr, "palletctl calibrate: %s: could not write the file\n", path.c_str());
    return kExitFailure;
  }
  return kExitOk;
}

int RunIntrinsics(const CommandLine& flags) {
  const StatusOr<ChessboardSpec> board = BoardFromFlags(flags);
  if (!board.ok()) return BadInput(board.status().message());
  const auto out = flags.Value("out");
  if (!out) return BadInput("--out is required");
  std::vector<std::string> images(flags.positional().begin() + 1, flags.positional().end());
  if (images.empty()) return BadInput("no images given");
  std::vector<std::vector<cv::Point2f>> views;
  cv::Size size;
  for (const std::string& path : images) {
    const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
    if (image.empty()) return BadInput(path + ": not a readable image");
    if (size.area() == 0) size = image.size();
    if (image.size() != size) return BadInput(path + ": image size differs from the first image's");
    const StatusOr<std::vector<cv::Point2f>> corners = DetectChessboard(image, *board);
    if (!corners.ok()) {
      std::fprintf(stderr, "palletctl calibrate: %s: rejected, %s\n", path.c_str(),
                   corners.status().message().c_str());
      continue;
    }
    views.push_back(*corners);
  }
  if (views.empty()) {
    // The usual cause is a board size given in squares: OpenCV finds a board
    // by its inner corners, one fewer per row and column.
    ChessboardSpec inner = *board;
    --inner.columns;
    --inner.rows;
    std::string error;
    const bool inner_found =
        inner.IsValid(&error) &&
        DetectChessboard(cv::imread(images.front(), cv::IMREAD_COLOR), inner).ok();
    const std::string smaller =
        std::to_string(board->columns - 1) + "x" + std::to_string(board->rows - 1);
    return BadInput(
        "the board was found in none of the images (" + std::to_string(images.size()) +
        " given). --board counts INNER corners per row and column (a board of 10x7 squares has "
        "9x6 inner corners)" +
        (inner_found ? ": with --board " + smaller + " it is found in " + images.front()
                     : "; check the size, and that the whole board is in view and in focus"));
  }
  const StatusOr<IntrinsicCalibrationResult> result = CalibrateIntrinsics(views, *board, size);
  if (!result.ok()) return BadInput(result.status().message());
  std::printf(
      "intrinsics from %zu of %zu images: reprojection RMS %.3f px, fx %.2f fy %.2f "
      "cx %.2f cy %.2f\n",
      views.size(), images.size(), result->rms, result->calibration.camera_matrix(0, 0),
      result->calibration.camera_matrix(1, 1), result->calibration.camera_matrix(0, 2),
      result->calibration.camera_matrix(1, 2));
  return Write(*out, result->calibration);
}

int RunExtrinsics(const CommandLine& flags) {
  const StatusOr<ChessboardSpec> board = BoardFromFlags(flags);
  if (!board.ok()) return BadInput(board.status().message());
  const auto out = flags.Value("out");
  const auto intrinsics_path = flags.Value("intrinsics");
  const auto pairs = flags.Value("pairs");
  if (!out || !intrinsics_path || !pairs)
    return BadInput("--intrinsics, --pairs and --out are required");
  const StatusOr<std::vector<double>> window = flags.Doubles("window-deg", 2);
  if (!window.ok()) return BadInput(window.status().message());
  BoardPointOptions points;
  points.min_angle = DegToRad((*window)[0]);
  points.max_angle = DegToRad((*window)[1]);
  if (std::string error; !points.IsValid(&error)) return BadInput("--window-deg: " + error);
  StatusOr<CameraCalibration> camera = ReadCalibrationFile(*intrinsics_path);
  if (!camera.ok()) return BadInput(camera.status().message());

  std::vector<std::filesystem::path> images;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(*pairs, ec)) {
    const std::string ext = entry.path().extension().string();
    if (ext == ".png" || ext == ".jpg" || ext == ".jpeg") images.push_back(entry.path());
  }
  if (ec) return BadInput(*pairs + ": " + ec.message());
  std::sort(images.begin(), images.end());
  std::vector<BoardObservation> observations;
  for (const std::filesystem::path& image_path : images) {
    std::filesystem::path scan_path = image_path;
    scan_path.replace_extension(".json");
    const std::string name = image_path.string();
    if (!std::filesystem::exists(scan_path)) {
      std::fprintf(stderr, "palletctl calibrate: %s: rejected, no %s beside it\n", name.c_str(),
                   scan_path.string().c_str());
      continue;
    }
    const cv::Mat image = cv::imread(name, cv::IMREAD_COLOR);
    if (image.cols != camera->image_width || image.rows != camera->image_height)
      return BadInput(name + ": not an image of the calibration's size");
    const StatusOr<std::vector<cv::Point2f>> corners = DetectChessboard(image, *board);
    if (!corners.ok()) {
      std::fprintf(stderr, "palletctl calibrate: %s: rejected, %s\n", name.c_str(),
                   corners.status().message().c_str());
      continue;
    }
    StatusOr<BoardObservation> obs = BoardPlaneFromCorners(*corners, *board, *camera);
    if (!obs.ok()) return BadInput(name + ": " + obs.status().message());
    const StatusOr<LocalizeFile> scans = ReadLocalizeRequestFile(scan_path.string());
    if (!scans.ok()) return BadInput(scans.status().message());
    const StatusOr<std::vector<Eigen::Vector2d>> hits =
        ExtractBoardPoints(scans->request->scans, points);
    if (!hits.ok()) {
      std::fprintf(stderr, "palletctl calibrate: %s: rejected, %s\n", scan_path.string().c_str(),
                   hits.status().message().c_str());
      continue;
    }
    obs->laser_points = *hits;
    observations.push_back(*obs);
  }
  const StatusOr<ExtrinsicCalibrationResult> result =
      CalibrateExtrinsics(observations, ExtrinsicCalibrationOptions(), &*camera);
  if (!result.ok()) return BadInput(*pairs + ": " + result.status().message());
  CameraCalibration& c = *camera;
  c.rotation = result->rotation;
  c.translation = result->translation;
  c.extrinsic_rms = result->rms;
  c.extrinsic_covariance = result->covariance;
  const Eigen::Vector2d sigmas = ExtrinsicSigmas(result->covariance);
  std::printf(
      "extrinsics from %d board poses, %d laser points: RMS %.2f mm, sigma rotation "
      "%.3f deg, translation %.2f mm; t = (%.4f, %.4f, %.4f)\n",
      result->poses, result->points, 1e3 * result->rms, RadToDeg(sigmas.x()), 1e3 * sigmas.y(),
      c.translation.x(), c.translation.y(), c.translation.z());
  return Write(*out, c);
}

}  // namespace

int RunCalibrate(const std::vector<std::string>& args) {
  if (!args.empty() && args.front() == "colour")
    return RunCalibrateColour(std::vector<std::string>(args.begin() + 1, args.end()));
  const CommandSpec spec = CalibrateSpec();
  CommandLine flags;
  if (const std::optional<int> done = ParseCommandLine(spec, args, &flags)) return *done;
  const std::string mode = flags.positional().empty() ? "" : flags.positional().front();
  if (mode == "intrinsics") return RunIntrinsics(flags);
  if (mode == "extrinsics") {
    if (flags.positional().size() > 1) return BadInput("extrinsics takes no positional arguments");
    return RunExtrinsics(flags);
  }
  std::fprintf(
      stderr,
      "palletctl calibrate: say intrinsics, extrinsics or colour (see palletctl %s --help)\n",
      spec.name);
  return kExitBadInput;
}

}  // namespace palletdock::palletctl
