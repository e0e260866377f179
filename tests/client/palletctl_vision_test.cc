// The camera side of palletctl, run as a user runs it: simulate-scan --image,
// calibrate intrinsics and extrinsics on rendered chessboards, and localize
// with an image; checked against the simulator's truth.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgcodecs.hpp>

#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "core/sim/calibration_board.h"
#include "core/sim/camera_renderer.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"
#include "core/vision/chessboard.h"
#include "palletdock/v1/localize.pb.h"
#include "palletdock/v1/sim.pb.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/json_io.h"
#include "proto/convert/request_files.h"
#include "tests/client/palletctl_runner.h"

namespace palletdock {
namespace {

namespace fs = std::filesystem;

// The A0 board of the calibration tests: 9 x 6 inner corners of 10 cm.
ChessboardSpec Board() {
  ChessboardSpec board;
  board.columns = 9;
  board.rows = 6;
  board.square = 0.10;
  return board;
}

class PalletctlVisionTest : public PalletctlTest {
 protected:
  // Renders boards held at poses drawn from `first_seed` on, keeping the
  // first `count` in which OpenCV finds the corners (at the steepest tilts it
  // does not), to DIR/STEM-N.png and, when `with_scans`, the 10 scans the
  // LIDAR takes of each to DIR/STEM-N.json. Returns the image paths.
  std::vector<std::string> WriteBoards(const fs::path& dir, const std::string& stem, int count,
                                       std::uint64_t first_seed, bool with_scans) {
    const CameraCalibration camera = SimulatedForkliftCamera();
    CameraRenderOptions render;
    render.supersampling = 2;
    const CameraRenderer renderer = *CameraRenderer::Create(camera, render);
    std::vector<std::string> paths;
    for (std::uint64_t seed = first_seed;
         seed < first_seed + 3 * count && static_cast<int>(paths.size()) < count; ++seed) {
      const StatusOr<CalibrationBoard> held =
          SampleCalibrationBoard(Board(), camera, render.lidar_height, seed);
      EXPECT_TRUE(held.ok()) << held.status().ToString();
      if (!held.ok()) break;
      const RenderedImage image =
          *renderer.RenderChessboard(Board(), held->board_in_lidar, Lighting(), seed);
      if (!DetectChessboard(image.bgr, Board()).ok()) continue;
      const fs::path base = dir / (stem + "-" + std::to_string(paths.size()));
      EXPECT_TRUE(cv::imwrite(base.string() + ".png", image.bgr));
      paths.push_back(base.string() + ".png");
      if (!with_scans) continue;
      LocalizeRequest request;
      request.scans = *SimulateScans(held->scene, SickS3000(), 10, Rng::Derive(seed, 1));
      std::ofstream(base.string() + ".json") << LocalizeRequestToJson(request, "euro");
    }
    EXPECT_EQ(paths.size(), static_cast<size_t>(count));
    return paths;
  }

  void WriteBlank(const fs::path& path) {
    ASSERT_TRUE(cv::imwrite(path.string(), cv::Mat(480, 640, CV_8UC3, cv::Scalar::all(128))));
  }

  // The simulator's camera with identity extrinsics: what `calibrate
  // intrinsics` would have written.
  std::string WriteIntrinsics() {
    CameraCalibration camera = SimulatedForkliftCamera();
    camera.rotation.setIdentity();
    camera.translation.setZero();
    return Write("intrinsics.json", CalibrationToJson(camera));
  }

  // simulate-scan --image into DIR: scenes of boxes beside the pallet.
  fs::path SimulateWithImages(int count) {
    const fs::path dir = dir_ / "scenes";
    const Outcome run = Palletctl("simulate-scan --kind boxes --seed 21 --count " +
                                  std::to_string(count) + " --out '" + dir.string() + "' --image");
    EXPECT_EQ(run.exit_status, 0) << run.err;
    return dir;
  }

  static Pose2d Truth(const fs::path& truth_file) {
    v1::SceneTruth truth;
    const Status s = JsonToMessage(ReadAll(truth_file), &truth);
    EXPECT_TRUE(s.ok()) << s.ToString();
    if (truth.pallets_size() == 0) return {};
    return {truth.pallets(0).x(), truth.pallets(0).y(), truth.pallets(0).theta()};
  }

  static void ExpectNear(const v1::LocalizeResult& r, const Pose2d& truth) {
    ASSERT_TRUE(r.accepted()) << r.file() << ": " << r.reason();
    EXPECT_LE(std::hypot(r.pose().x() - truth.x, r.pose().y() - truth.y), 0.03) << r.file();
    EXPECT_LE(std::abs(AngleDifference(r.pose().theta(), truth.theta)), DegToRad(1.5)) << r.file();
  }
};

TEST_F(PalletctlVisionTest, SimulateScanWritesTheImageAndTheCalibration) {
  const fs::path dir = SimulateWithImages(2);
  for (const char* stem : {"scene-0001", "scene-0002"}) {
    const cv::Mat image = cv::imread((dir / (std::string(stem) + ".png")).string());
    ASSERT_FALSE(image.empty()) << stem;
    EXPECT_EQ(image.cols, 640);
    EXPECT_EQ(image.rows, 480);
  }
  const StatusOr<CameraCalibration> calib = ReadCalibrationFile((dir / "calib.json").string());
  ASSERT_TRUE(calib.ok()) << calib.status().ToString();
  const CameraCalibration truth = SimulatedForkliftCamera();
  EXPECT_EQ(calib->image_width, truth.image_width);
  EXPECT_EQ(calib->image_height, truth.image_height);
  EXPECT_LT((calib->camera_matrix - truth.camera_matrix).norm(), 1e-6);
  EXPECT_LT((calib->rotation - truth.rotation).norm(), 1e-9);
  EXPECT_LT((calib->translation - truth.translation).norm(), 1e-9);
}

TEST_F(PalletctlVisionTest, LocalizeWithAnImageFindsThePallet) {
  const fs::path dir = SimulateWithImages(3);
  const std::string calib = (dir / "calib.json").string();
  const std::string request = (dir / "scene-0001.json").string();

  // One image for one request.
  const Outcome one =
      Palletctl("localize --local --json --image '" + (dir / "scene-0001.png").string() +
                "' --calib '" + calib + "' '" + request + "'");
  ASSERT_EQ(one.exit_status, 0) << one.err;
  ASSERT_EQ(Lines(one.out).size(), 1u) << one.out;
  v1::LocalizeResult with_image;
  ASSERT_TRUE(JsonToMessage(Lines(one.out)[0], &with_image).ok()) << one.out;
  ExpectNear(with_image, Truth(dir / "scene-0001.truth.json"));
  ASSERT_TRUE(with_image.has_points_removed_by_filter()) << one.out;
  EXPECT_GT(with_image.points_removed_by_filter(), 0) << "the boxes' returns stay";

  // Without an image nothing is removed.
  const Outcome plain = Palletctl("localize --local --json '" + request + "'");
  ASSERT_EQ(plain.exit_status, 0) << plain.err;
  v1::LocalizeResult without_image;
  ASSERT_TRUE(JsonToMessage(Lines(plain.out)[0], &without_image).ok()) << plain.out;
  EXPECT_EQ(without_image.points_removed_by_filter(), 0);

  // Images paired to requests by stem.
  const Outcome many =
      Palletctl("localize --local --json --image-dir '" + dir.string() + "' --calib '" + calib +
                "' '" + request + "' '" + (dir / "scene-0002.json").string() + "' '" +
                (dir / "scene-0003.json").string() + "'");
  ASSERT_EQ(many.exit_status, 0) << many.err;
  const std::vector<std::string> lines = Lines(many.out);
  ASSERT_EQ(lines.size(), 3u) << many.out;
  for (int i = 0; i < 3; ++i) {
    v1::LocalizeResult r;
    ASSERT_TRUE(JsonToMessage(lines[i], &r).ok()) << lines[i];
    const std::string stem = "scene-000" + std::to_string(i + 1);
    EXPECT_EQ(fs::path(r.file()).stem().string(), stem);
    ExpectNear(r, Truth(dir / (stem + ".truth.json")));
    if (i == 0) {
      EXPECT_EQ(r.points_removed_by_filter(), with_image.points_removed_by_filter());
    }
  }
}

// The README's camera example: boxes of another colour flush against the
// pallet. On flush-boxes seed 5 (a kraft box 1-3 cm from the pallet's side)
// LIDAR alone rejects the pallet; the colour filter removes the box's
// returns and the pallet is accepted at its true pose. Over seeds 1-40 the
// camera never turns a right answer into a wrong or missing one.
TEST_F(PalletctlVisionTest, FlushBoxesOfAnotherColourNeedTheCamera) {
  const fs::path dir = dir_ / "flush";
  const Outcome simulated = Palletctl(
      "simulate-scan --kind flush-boxes --seed 1 --count 40 --out '" + dir.string() + "' --image");
  ASSERT_EQ(simulated.exit_status, 0) << simulated.err;
  std::string requests;
  for (int i = 1; i <= 40; ++i) {
    char name[32];
    std::snprintf(name, sizeof(name), "scene-%04d.json", i);
    requests += " '" + (dir / name).string() + "'";
  }
  const Outcome plain = Palletctl("localize --local --json" + requests);
  const Outcome camera = Palletctl("localize --local --json --image-dir '" + dir.string() +
                                   "' --calib '" + (dir / "calib.json").string() + "'" + requests);
  ASSERT_EQ(plain.exit_status, 0) << plain.err;
  ASSERT_EQ(camera.exit_status, 0) << camera.err;
  const std::vector<std::string> plain_lines = Lines(plain.out), camera_lines = Lines(camera.out);
  ASSERT_EQ(plain_lines.size(), 40u) << plain.out;
  ASSERT_EQ(camera_lines.size(), 40u) << camera.out;
  // Right: accepted within 3 cm and 1.5 deg of the truth file's pose.
  auto right = [](const v1::LocalizeResult& r, const Pose2d& truth) {
    return r.accepted() && std::hypot(r.pose().x() - truth.x, r.pose().y() - truth.y) <= 0.03 &&
           std::abs(AngleDifference(r.pose().theta(), truth.theta)) <= DegToRad(1.5);
  };
  int plain_right = 0, camera_right = 0;
  for (int i = 0; i < 40; ++i) {
    v1::LocalizeResult without_image, with_image;
    ASSERT_TRUE(JsonToMessage(plain_lines[i], &without_image).ok()) << plain_lines[i];
    ASSERT_TRUE(JsonToMessage(camera_lines[i], &with_image).ok()) << camera_lines[i];
    const Pose2d truth =
        Truth(dir / (fs::path(without_image.file()).stem().string() + ".truth.json"));
    plain_right += right(without_image, truth);
    camera_right += right(with_image, truth);
    EXPECT_TRUE(right(with_image, truth) || !right(without_image, truth))
        << "the camera cost " << with_image.file() << ": " << with_image.reason();
    if (i == 4) {  // seed 5, the README's example
      EXPECT_FALSE(without_image.accepted()) << plain_lines[i];
      EXPECT_TRUE(right(with_image, truth)) << camera_lines[i];
      EXPECT_GT(with_image.points_removed_by_filter(), 10) << camera_lines[i];
    }
  }
  EXPECT_GT(camera_right, plain_right);
}

TEST_F(PalletctlVisionTest, AnImageOfTheWrongSizeIsBadInputNamingIt) {
  const fs::path dir = SimulateWithImages(1);
  const fs::path small = dir_ / "small.png";
  ASSERT_TRUE(cv::imwrite(small.string(), cv::Mat(240, 320, CV_8UC3, cv::Scalar::all(90))));
  const Outcome run =
      Palletctl("localize --local --image '" + small.string() + "' --calib '" +
                (dir / "calib.json").string() + "' '" + (dir / "scene-0001.json").string() + "'");
  EXPECT_EQ(run.exit_status, 2) << run.out << run.err;
  EXPECT_NE(run.err.find("small.png"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("320x240"), std::string::npos) << run.err;
}

TEST_F(PalletctlVisionTest, CalibrateIntrinsicsFromRenderedBoards) {
  const fs::path images = dir_ / "boards";
  fs::create_directories(images);
  std::string args;
  for (const std::string& path : WriteBoards(images, "board", 10, 5000, false))
    args += " '" + path + "'";
  WriteBlank(images / "blank.png");
  args += " '" + (images / "blank.png").string() + "'";
  const std::string out = (dir_ / "calib.json").string();
  const Outcome run =
      Palletctl("calibrate intrinsics --board 9x6 --square 0.10 --out '" + out + "'" + args);
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_NE(run.out.find("reprojection RMS"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("from 10 of 11 images"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("blank.png: rejected"), std::string::npos) << run.err;
  const StatusOr<CameraCalibration> calib = ReadCalibrationFile(out);
  ASSERT_TRUE(calib.ok()) << calib.status().ToString();
  const CameraCalibration truth = SimulatedForkliftCamera();
  EXPECT_NEAR(calib->camera_matrix(0, 0) / truth.camera_matrix(0, 0), 1.0, 0.005);
  EXPECT_NEAR(calib->camera_matrix(1, 1) / truth.camera_matrix(1, 1), 1.0, 0.005);
  EXPECT_EQ(calib->image_width, 640);
}

TEST_F(PalletctlVisionTest, BoardSizeInSquaresGetsTheInnerCornersHint) {
  const fs::path images = dir_ / "boards";
  fs::create_directories(images);
  std::string args;
  // One image: OpenCV takes seconds to give up on a board it does not find.
  for (const std::string& path : WriteBoards(images, "board", 1, 5000, false))
    args += " '" + path + "'";
  // The 9x6 board has 10x7 squares: what a user counts first.
  const Outcome run = Palletctl("calibrate intrinsics --board 10x7 --square 0.10 --out '" +
                                (dir_ / "calib.json").string() + "'" + args);
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_NE(
      run.err.find("the board was found in none of the images (1 given). --board counts INNER "
                   "corners per row and column"),
      std::string::npos)
      << run.err;
  EXPECT_NE(run.err.find("with --board 9x6 it is found in " + (images / "board-0.png").string()),
            std::string::npos)
      << run.err;
}

TEST_F(PalletctlVisionTest, CalibrateExtrinsicsFromPairsNamesTheBadOnes) {
  const fs::path pairs = dir_ / "pairs";
  fs::create_directories(pairs);
  WriteBoards(pairs, "pose", 8, 9000, true);
  // A board image without its scans, and scans with an image showing no board.
  const fs::path lonely = dir_ / "lonely";
  fs::create_directories(lonely);
  fs::copy_file(WriteBoards(lonely, "lonely", 1, 9100, false).at(0), pairs / "lonely.png");
  WriteBlank(pairs / "blank.png");
  fs::copy_file(pairs / "pose-0.json", pairs / "blank.json");
  const std::string intrinsics = WriteIntrinsics();
  const std::string out = (dir_ / "calib.json").string();
  const Outcome run = Palletctl(
      "calibrate extrinsics --intrinsics '" + intrinsics + "' --pairs '" + pairs.string() +
      "' --window-deg -45,45 --board 9x6 --square 0.10 --out '" + out + "'");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_NE(run.out.find("from 8 board poses"), std::string::npos) << run.out;
  EXPECT_NE(run.err.find("lonely.png: rejected"), std::string::npos) << run.err;
  EXPECT_NE(run.err.find("blank.png: rejected"), std::string::npos) << run.err;
  const StatusOr<CameraCalibration> calib = ReadCalibrationFile(out);
  ASSERT_TRUE(calib.ok()) << calib.status().ToString();
  const CameraCalibration truth = SimulatedForkliftCamera();
  const double rotation_error =
      RadToDeg(Eigen::AngleAxisd(calib->rotation * truth.rotation.transpose()).angle());
  std::printf("palletctl calibrate extrinsics: %.2f mm, %.3f deg from the truth\n",
              1e3 * (calib->translation - truth.translation).norm(), rotation_error);
  EXPECT_LT((calib->translation - truth.translation).norm(), 0.01);
  EXPECT_LT(rotation_error, 0.5);
  EXPECT_TRUE(calib->extrinsic_covariance.has_value());
  EXPECT_TRUE(calib->extrinsic_rms.has_value());

  // Too few usable pairs is bad input naming the directory.
  fs::path few = dir_ / "few";
  fs::create_directories(few);
  for (const char* stem : {"pose-0", "pose-1"}) {
    fs::copy_file(pairs / (std::string(stem) + ".png"), few / (std::string(stem) + ".png"));
    fs::copy_file(pairs / (std::string(stem) + ".json"), few / (std::string(stem) + ".json"));
  }
  const Outcome too_few =
      Palletctl("calibrate extrinsics --intrinsics '" + intrinsics + "' --pairs '" + few.string() +
                "' --window-deg -45,45 --board 9x6 --square 0.10 --out '" + out + "'");
  EXPECT_EQ(too_few.exit_status, 2);
  EXPECT_NE(too_few.err.find(few.string()), std::string::npos) << too_few.err;
}

// A site's pallets learned as a user would: simulated scenes of new pine
// pallets in dim light, calibrate colour on the clean ones, then localize
// boxes scenes (wood-coloured cardboard beside) with the learned model.
TEST_F(PalletctlVisionTest, CalibrateColourThenLocalizeWithTheLearnedModel) {
  const fs::path clean = dir_ / "clean", boxes = dir_ / "boxes";
  const std::string look =
      " --image --pallet-look new-pine --brightness 0.6 --colour-temperature 0.5";
  ASSERT_EQ(Palletctl("simulate-scan --kind clean --seed 31 --count 6 --out '" + clean.string() +
                      "'" + look)
                .exit_status,
            0);
  ASSERT_EQ(Palletctl("simulate-scan --kind boxes --seed 41 --count 3 --wood-boxes 0.5 --out '" +
                      boxes.string() + "'" + look)
                .exit_status,
            0);
  const std::string calib = (clean / "calib.json").string();
  const std::string model = (dir_ / "colour.json").string();
  std::string requests;
  for (int i = 1; i <= 6; ++i)
    requests += " '" + (clean / ("scene-000" + std::to_string(i) + ".json")).string() + "'";
  const Outcome learned =
      Palletctl("calibrate colour --calib '" + calib + "' --out '" + model + "'" + requests);
  ASSERT_EQ(learned.exit_status, 0) << learned.err;
  EXPECT_NE(learned.out.find("learned from 6 of 6 images"), std::string::npos) << learned.out;
  EXPECT_NE(learned.out.find("pallet pixels"), std::string::npos) << learned.out;

  std::string box_requests;
  for (int i = 1; i <= 3; ++i)
    box_requests += " '" + (boxes / ("scene-000" + std::to_string(i) + ".json")).string() + "'";
  const Outcome run =
      Palletctl("localize --local --json --image-dir '" + boxes.string() + "' --calib '" + calib +
                "' --colour-model '" + model + "'" + box_requests);
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const std::vector<std::string> lines = Lines(run.out);
  ASSERT_EQ(lines.size(), 3u) << run.out;
  for (int i = 0; i < 3; ++i) {
    v1::LocalizeResult r;
    ASSERT_TRUE(JsonToMessage(lines[i], &r).ok()) << lines[i];
    ExpectNear(r, Truth(boxes / ("scene-000" + std::to_string(i + 1) + ".truth.json")));
    EXPECT_TRUE(r.vision() == "applied" || r.vision() == "fallback") << lines[i];
    if (r.vision() == "fallback") {
      EXPECT_FALSE(r.vision_fallback_reason().empty());
    }
  }
  // Without an image vision is off; the table says how vision took part.
  const Outcome plain = Palletctl("localize --local --json" + box_requests);
  v1::LocalizeResult off;
  ASSERT_TRUE(JsonToMessage(Lines(plain.out).at(0), &off).ok()) << plain.out;
  EXPECT_EQ(off.vision(), "off");
  const Outcome table =
      Palletctl("localize --local --image-dir '" + boxes.string() + "' --calib '" + calib +
                "' --colour-model '" + model + "'" + box_requests);
  ASSERT_EQ(table.exit_status, 0) << table.err;
  EXPECT_NE(table.out.find("vision "), std::string::npos) << table.out;
}

TEST_F(PalletctlVisionTest, BadColourModelsAndRequestsWithoutImagesAreNamed) {
  const fs::path dir = SimulateWithImages(1);
  const std::string calib = (dir / "calib.json").string();
  const std::string request = (dir / "scene-0001.json").string();
  const std::string singular =
      Write("singular.json",
            R"({"pallet": [{"mean": [0.1, 0.4], "covariance": [1e-3, 1e-3, 1e-3, 1e-3]}]})");
  const Outcome bad = Palletctl("localize --local --image-dir '" + dir.string() + "' --calib '" +
                                calib + "' --colour-model '" + singular + "' '" + request + "'");
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_NE(bad.err.find("singular.json: pallet[0].covariance: singular"), std::string::npos)
      << bad.err;
  const std::string counts =
      Write("counts.json", R"({"pallet": [{"mean": [0.1], "covariance": [1e-3, 0, 0, 1e-3]}]})");
  const Outcome wrong = Palletctl("localize --local --image-dir '" + dir.string() + "' --calib '" +
                                  calib + "' --colour-model '" + counts + "' '" + request + "'");
  EXPECT_EQ(wrong.exit_status, 2);
  EXPECT_NE(wrong.err.find("counts.json: pallet[0].mean: expected 2 numbers, got 1"),
            std::string::npos)
      << wrong.err;

  const fs::path lonely = dir_ / "lonely.json";
  fs::copy_file(request, lonely);
  const Outcome no_image = Palletctl("calibrate colour --calib '" + calib + "' --out '" +
                                     (dir_ / "out.json").string() + "' '" + lonely.string() + "'");
  EXPECT_EQ(no_image.exit_status, 2);
  EXPECT_NE(no_image.err.find("lonely.json: no image lonely.png or .jpg"), std::string::npos)
      << no_image.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.json"));
}

}  // namespace
}  // namespace palletdock
