// palletctl calibrate colour: a site's colour model learned from its own
// localizations (requests with the image taken with their scans).
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <string>
#include <vector>

#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "core/localize/localizer.h"
#include "core/vision/colour_calibration.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/request_files.h"

namespace palletdock::palletctl {
namespace {

// Seed of the localizer and of k-means without --seed.
constexpr int kDefaultSeed = 1;

// The command line of `palletctl calibrate colour`: its flags, their help
// and defaults.
CommandSpec ColourSpec() {
  const ColourCalibrationOptions options;
  return {
      "calibrate colour",
      "usage: palletctl calibrate colour --calib FILE --out FILE [--image-dir DIR]\n"
      "                                  [--min-match R] [--pallet-components N]\n"
      "                                  [--background-components N] [--seed N] REQUEST.json...\n"
      "\n"
      "Learns the vision filter's colour model (for localize --colour-model and\n"
      "palletdockd's vision.colour_model_file) from the site's own pallets: each\n"
      "REQUEST.json (a localize request) with its image STEM.png or STEM.jpg is\n"
      "localized with LIDAR alone; where the fit is accepted with confidence, the\n"
      "fitted pallet's blocks are projected into the image as pallet pixels and the\n"
      "rest (away from the pallet) is background. Use scenes where the pallet is\n"
      "the only one in view: another pallet's pixels would be learned as background.\n"
      "Prints how many images and pixels were used.\n"
      "\n",
      {
          {"calib", "FILE", "camera calibration (JSON, docs/formats.md)"},
          {"out", "FILE", "colour model file to write (JSON, docs/formats.md)"},
          {"image-dir", "DIR", "where the images are", "beside each request"},
          {"min-match", "R", "least acceptance match ratio of a fit to learn from, in [0, 1]",
           cli::FormatNumber(options.min_match_ratio)},
          {"pallet-components", "N", "most pallet colours in the mixture, a count in [1, 16]",
           std::to_string(options.learning.pallet_components)},
          {"background-components", "N", "most background colours, a count in [0, 32], 0 for none",
           std::to_string(options.learning.background_components)},
          {"seed", "N", "seed of the localizer and of k-means, an integer >= 0",
           std::to_string(kDefaultSeed)},
      },
      "\n"
      "Exit status: 0 when the model was written, 2 for bad input (a request without\n"
      "an image, no usable request; the message names the file), 1 when the file\n"
      "could not be written.\n"};
}

int BadInput(const std::string& message) {
  std::fprintf(stderr, "palletctl calibrate colour: %s\n", message.c_str());
  return kExitBadInput;
}

StatusOr<std::string> ImageBeside(const std::string& request,
                                  const std::optional<std::string>& dir) {
  const std::filesystem::path folder =
      dir ? std::filesystem::path(*dir) : std::filesystem::path(request).parent_path();
  const std::string stem = std::filesystem::path(request).stem().string();
  for (const char* ext : {".png", ".jpg", ".jpeg"}) {
    if (std::filesystem::exists(folder / (stem + ext))) return (folder / (stem + ext)).string();
  }
  return Status::InvalidArgument(request + ": no image " + stem + ".png or .jpg in " +
                                 (folder.empty() ? std::string(".") : folder.string()));
}

StatusOr<int> IntegerFlag(const CommandLine& flags, const char* name, int fallback, int lo,
                          int hi) {
  const StatusOr<long long> v = flags.Integer(name, fallback);
  if (!v.ok()) return v.status();
  if (*v < lo || *v > hi)
    return Status::InvalidArgument(std::string("--") + name + ": must be in [" +
                                   std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(*v);
}

}  // namespace

int RunCalibrateColour(const std::vector<std::string>& args) {
  CommandLine flags;
  if (const std::optional<int> done = ParseCommandLine(ColourSpec(), args, &flags)) return *done;
  if (!flags.Has("calib")) return BadInput("--calib FILE is required");
  if (!flags.Has("out")) return BadInput("--out FILE is required");
  if (flags.positional().empty()) return BadInput("no request files given");
  const StatusOr<CameraCalibration> calibration = ReadCalibrationFile(*flags.Value("calib"));
  if (!calibration.ok()) return BadInput(calibration.status().message());

  ColourCalibrationOptions options;
  const StatusOr<double> min_match = flags.Double("min-match", options.min_match_ratio);
  if (!min_match.ok()) return BadInput(min_match.status().message());
  options.min_match_ratio = *min_match;
  const StatusOr<int> pallet =
      IntegerFlag(flags, "pallet-components", options.learning.pallet_components, 1, 16);
  if (!pallet.ok()) return BadInput(pallet.status().message());
  options.learning.pallet_components = *pallet;
  const StatusOr<int> background =
      IntegerFlag(flags, "background-components", options.learning.background_components, 0, 32);
  if (!background.ok()) return BadInput(background.status().message());
  options.learning.background_components = *background;
  const StatusOr<int> seed = IntegerFlag(flags, "seed", kDefaultSeed, 0, 1 << 30);
  if (!seed.ok()) return BadInput(seed.status().message());
  options.learning.seed = static_cast<std::uint64_t>(*seed);
  if (std::string error; !options.IsValid(&error)) return BadInput(error);
  LocalizerOptions localizer_options;
  localizer_options.seed = static_cast<std::uint64_t>(*seed);

  const auto started = std::chrono::steady_clock::now();
  // Every request must use one model: the masks are its blocks.
  std::optional<LocalizeFile> first;
  std::vector<ColourCalibrationSample> samples;
  for (const std::string& path : flags.positional()) {
    StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
    if (!file.ok()) return BadInput(file.status().message());
    if (first && file->model_name != first->model_name)
      return BadInput(path + ": model: '" + file->model_name + "', but " +
                      flags.positional().front() + " uses '" + first->model_name +
                      "' (one pallet model per calibration)");
    const StatusOr<std::string> image_path = ImageBeside(path, flags.Value("image-dir"));
    if (!image_path.ok()) return BadInput(image_path.status().message());
    ColourCalibrationSample sample;
    sample.name = path;
    sample.image = cv::imread(*image_path, cv::IMREAD_COLOR);
    if (sample.image.empty()) return BadInput(*image_path + ": not a readable image");
    sample.request = *file->request;
    samples.push_back(std::move(sample));
    if (!first) first = std::move(file).value();
  }
  const StatusOr<ColourCalibrationSummary> summary =
      CalibrateColour(Localizer(localizer_options), *calibration, first->model, samples, options);
  if (!summary.ok()) return BadInput(summary.status().message());
  for (const std::string& skipped : summary->skipped)
    std::fprintf(stderr, "palletctl calibrate colour: left out %s\n", skipped.c_str());
  const std::string out = *flags.Value("out");
  const std::string note = "palletctl calibrate colour: " + std::to_string(summary->images_used) +
                           " images, " + std::to_string(summary->pallet_pixels) + " pallet and " +
                           std::to_string(summary->background_pixels) + " background pixels";
  std::ofstream file(out, std::ios::binary | std::ios::trunc);
  file << ColourModelToJson(summary->model, note) << "\n";
  if (!file) {
    std::fprintf(stderr, "palletctl calibrate colour: %s: could not write the file\n", out.c_str());
    return kExitFailure;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf(
      "learned from %d of %zu images: %ld pallet pixels, %ld background pixels; %zu pallet and "
      "%zu background colours; %.1f s; wrote %s\n",
      summary->images_used, samples.size(), summary->pallet_pixels, summary->background_pixels,
      summary->model.pallet.size(), summary->model.background.size(), seconds, out.c_str());
  return kExitOk;
}

}  // namespace palletdock::palletctl
