#include "core/vision/chessboard.h"

#include <cmath>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "core/common/option_checks.h"

namespace palletdock {

bool ChessboardSpec::IsValid(std::string* error) const {
  // OpenCV needs at least 3 corners each way to tell the board's orientation.
  if (columns < 3 || columns > 100) return OptionError(error, "columns: must be in [3, 100]");
  if (rows < 3 || rows > 100) return OptionError(error, "rows: must be in [3, 100]");
  if (columns == rows)
    return OptionError(error, "rows: must differ from columns (else the board is ambiguous)");
  if (!(std::isfinite(square) && square > 0.0 && square < 1.0))
    return OptionError(error, "square: must be in (0, 1) metres");
  if (!(std::isfinite(border) && border >= 0.5 && border <= 10.0))
    return OptionError(error, "border: must be in [0.5, 10] squares");
  return true;
}

std::vector<cv::Point3f> ChessboardSpec::ObjectPoints() const {
  std::vector<cv::Point3f> points;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c)
      points.emplace_back(static_cast<float>(c * square), static_cast<float>(r * square), 0.0f);
  }
  return points;
}

std::vector<Eigen::Vector3d> ChessboardSpec::CornerPositions() const {
  std::vector<Eigen::Vector3d> points;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) points.emplace_back(c * square, r * square, 0.0);
  }
  return points;
}

StatusOr<ChessboardSpec> ParseBoardSize(const std::string& text, const std::string& field) {
  ChessboardSpec board;
  const size_t x = text.find('x');
  try {
    size_t used = 0;
    if (x == std::string::npos) throw std::invalid_argument(text);
    board.columns = std::stoi(text.substr(0, x), &used);
    if (used != x) throw std::invalid_argument(text);
    const std::string rest = text.substr(x + 1);
    board.rows = std::stoi(rest, &used);
    if (used != rest.size()) throw std::invalid_argument(text);
  } catch (const std::exception&) {
    return Status::InvalidArgument(field + ": expected COLUMNSxROWS of inner corners, e.g. 9x6");
  }
  if (std::string error; !board.IsValid(&error))
    return Status::InvalidArgument(field + ": " + error);
  return board;
}

StatusOr<std::vector<cv::Point2f>> DetectChessboard(const cv::Mat& image,
                                                    const ChessboardSpec& board) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3))
    return Status::InvalidArgument("image: must be a non-empty 8-bit grey or colour image");
  cv::Mat grey;
  if (image.channels() == 3) {
    cv::cvtColor(image, grey, cv::COLOR_BGR2GRAY);
  } else {
    grey = image;
  }
  std::vector<cv::Point2f> corners;
  const bool found = cv::findChessboardCorners(
      grey, cv::Size(board.columns, board.rows), corners,
      cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK);
  if (!found) return Status::NotFound("no complete chessboard found");
  cv::cornerSubPix(grey, corners, cv::Size(5, 5), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-3));
  return corners;
}

}  // namespace palletdock
