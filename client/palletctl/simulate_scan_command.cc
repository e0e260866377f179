// palletctl simulate-scan: writes simulated scenes as localize request files
// with their truth beside them, for trying and measuring the localizer.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "core/common/random.h"
#include "core/geometry/angle.h"
#include "core/model/builtin_models.h"
#include "core/sim/camera_renderer.h"
#include "core/sim/lidar_simulator.h"
#include "core/sim/scanner.h"
#include "core/sim/scene_generator.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/request_files.h"

namespace palletdock::palletctl {
namespace {

// Bounds the work and disk one command can cause.
constexpr long long kMaxScenes = 100000;
// The scan noise of a scene comes from its own stream, so changing --scans
// or --range-noise never changes the scene itself.
constexpr std::uint64_t kScanNoiseStream = 1;
// The camera's sensor noise likewise.
constexpr std::uint64_t kImageNoiseStream = 2;

struct Settings {
  SceneKind kind = SceneKind::kClean;
  std::uint64_t seed = 0;
  std::string out;
  long long count = 1;
  int scans = 10;
  std::string model_name = kDefaultModelName;
  SceneGeneratorOptions generator;
  bool image = false;
  AppearanceOptions appearance;
  Lighting lighting;
};

// The command line of `palletctl simulate-scan`: its flags, their help and
// defaults (those of Settings).
CommandSpec SimulateScanSpec() {
  const Settings defaults;
  return {
      "simulate-scan",
      "usage: palletctl simulate-scan --kind KIND --out DIR [--seed N] [--count M] [--scans K]\n"
      "                               [--scanner s3000|s3000-field|oem1000] [--model NAME]\n"
      "                               [--range-noise M] [--no-prior] [--image]\n"
      "                               [--pallet-look LOOK] [--brightness B]\n"
      "                               [--colour-temperature T] [--wood-boxes P]\n"
      "\n"
      "Draws M scenes from seeds N, N+1, ... and writes each as DIR/scene-0001.json (a\n"
      "localize request, docs/formats.md) and DIR/scene-0001.truth.json (the true pallet\n"
      "poses and what a localizer should answer), creating DIR.\n"
      "\n",
      {
          {"kind", "KIND",
           "clean, boxes, pipes, wall, adjacent, frontal, empty, worn, side-on, blocked, "
           "long-side, closed-side, corridor-blocked, corridor-clear or flush-boxes (worn: a "
           "pallet off "
           "its drawing as real ones are: rows deeper, blocks narrower, now and then one "
           "missing; side-on: a pallet seen along its side, its front edge-on; blocked: a "
           "pallet with a pipe or box in front of its fork openings; long-side: a four-way "
           "pallet (euro, half_euro) seen along its long side, to be entered there; "
           "closed-side: a two-way pallet (--model gma_48x40) seen along its closed side; "
           "corridor-blocked: a pipe or box 0.65 m or more before the openings, in the "
           "corridor the truck sweeps on its final approach; corridor-clear: the same "
           "obstacle beside that corridor; flush-boxes: boxes standing 0.5-3 cm from the "
           "pallet's sides or back, one object with it to the LIDAR, another colour to "
           "the camera. The truth file says what a localizer should "
           "answer: its verdict, entry face and entry pose)"},
          {"seed", "N",
           "seed of the first scene, an integer >= 0; the same seed gives the same files", "1"},
          {"out", "DIR", "directory to write to"},
          {"count", "M", "scenes to write, a count", std::to_string(defaults.count)},
          {"scans", "K", "scans per request, averaged by the localizer, a count",
           std::to_string(defaults.scans)},
          {"scanner", "NAME",
           "simulated scanner: s3000 (default), s3000-field (an S3000 as real warehouse "
           "scans showed it: 2 cm range offset, 0.5 % scale error, more mixed pixels and "
           "dropouts) or oem1000"},
          {"model", "NAME", "built-in pallet model", kDefaultModelName},
          {"range-noise", "M", "range noise standard deviation, metres",
           "the scanner's, 0.01 for s3000, 0.012 for s3000-field"},
          {"no-prior", "", "leave the prior out: the localizer then detects"},
          {"image", "",
           "also write DIR/scene-0001.png, what the simulated truck's camera sees, and "
           "DIR/calib.json, its calibration"},
          {"pallet-look", "LOOK",
           "with --image: how the pallets look: simulated-wood (default), new-pine, brown, "
           "grey-wood, blue, red or plastic"},
          {"brightness", "B",
           "with --image: light level, a factor, 1 nominal (0.3 .. 2 are a warehouse's range)",
           cli::FormatNumber(defaults.lighting.brightness)},
          {"colour-temperature", "T",
           "with --image: -1 cold (about 9000 K) .. +1 warm (about 3500 K) light",
           cli::FormatNumber(defaults.lighting.colour_temperature)},
          {"wood-boxes", "P",
           "with --image: chance in [0, 1] that a box is wood-coloured (kraft cardboard with "
           "the other looks)",
           cli::FormatNumber(defaults.appearance.wood_like_probability)},
      },
      "\n"
      "Exit status: 0 when every file was written, 2 for bad options, 1 when a file\n"
      "could not be written.\n"};
}

// --kind, --seed, --out, --count and --scans into `s`.
Status ReadSceneFlags(const CommandLine& flags, Settings* s) {
  const auto kind = flags.Value("kind");
  if (!kind) return Status::InvalidArgument("--kind is required (see --help)");
  const StatusOr<SceneKind> parsed_kind = ParseSceneKind(*kind);
  if (!parsed_kind.ok()) return parsed_kind.status().WithContext("--kind");
  s->kind = *parsed_kind;

  // Defaults to 1, as every other command's --seed does.
  const StatusOr<long long> seed = flags.Integer("seed", 1);
  if (!seed.ok()) return seed.status();
  if (*seed < 0) return Status::InvalidArgument("--seed: must be >= 0");
  s->seed = static_cast<std::uint64_t>(*seed);

  const auto out = flags.Value("out");
  if (!out || out->empty()) return Status::InvalidArgument("--out is required (see --help)");
  s->out = *out;

  const StatusOr<long long> count = flags.Integer("count", s->count);
  if (!count.ok()) return count.status();
  if (*count < 1 || *count > kMaxScenes)
    return Status::InvalidArgument("--count: must be in [1, " + std::to_string(kMaxScenes) + "]");
  s->count = *count;

  const StatusOr<long long> scans = flags.Integer("scans", s->scans);
  if (!scans.ok()) return scans.status();
  if (*scans < 1 || *scans > kMaxScansPerRequest)
    return Status::InvalidArgument("--scans: must be in [1, " +
                                   std::to_string(kMaxScansPerRequest) + "]");
  s->scans = static_cast<int>(*scans);
  return Status::Ok();
}

// --scanner, --range-noise, --model and --no-prior into `s`.
Status ReadScannerAndModelFlags(const CommandLine& flags, Settings* s) {
  StatusOr<ScannerSpec> scanner = ScannerByName(flags.Value("scanner").value_or("s3000"));
  if (!scanner.ok()) return scanner.status().WithContext("--scanner");
  const StatusOr<double> noise = flags.Double("range-noise", scanner->range_sigma);
  if (!noise.ok()) return noise.status();
  if (*noise < 0.0 || *noise >= 1.0)
    return Status::InvalidArgument("--range-noise: must be in [0, 1) metres");
  scanner->range_sigma = *noise;
  s->generator.scanner = *scanner;

  s->model_name = flags.Value("model").value_or(kDefaultModelName);
  StatusOr<PalletModel> model = BuiltinModel(s->model_name);
  if (!model.ok()) {
    std::string known;
    for (const std::string& n : BuiltinModelNames()) known += (known.empty() ? "" : ", ") + n;
    return Status::InvalidArgument("--model: '" + s->model_name + "' is not a built-in model (" +
                                   known + ")");
  }
  s->generator.model = std::move(model).value();
  s->generator.give_prior = !flags.Has("no-prior");
  return Status::Ok();
}

// --image and what only it takes: --pallet-look, --brightness,
// --colour-temperature and --wood-boxes, into `s`.
Status ReadImageFlags(const CommandLine& flags, Settings* s) {
  s->image = flags.Has("image");
  for (const char* flag : {"pallet-look", "brightness", "colour-temperature", "wood-boxes"}) {
    if (flags.Has(flag) && !s->image)
      return Status::InvalidArgument(std::string("--") + flag + ": needs --image");
  }
  if (const auto look = flags.Value("pallet-look")) {
    StatusOr<PalletLook> parsed = ParsePalletLook(*look);
    if (!parsed.ok()) return parsed.status().WithContext("--pallet-look");
    s->appearance.pallet_look = *parsed;
  }
  const StatusOr<double> brightness = flags.Double("brightness", s->lighting.brightness);
  if (!brightness.ok()) return brightness.status();
  s->lighting.brightness = *brightness;
  const StatusOr<double> temperature =
      flags.Double("colour-temperature", s->lighting.colour_temperature);
  if (!temperature.ok()) return temperature.status();
  s->lighting.colour_temperature = *temperature;
  if (std::string error; !s->lighting.IsValid(&error))
    return Status::InvalidArgument(
        "--" +
        std::string(error.rfind("brightness", 0) == 0 ? "brightness" : "colour-temperature") +
        ": " + error);
  const StatusOr<double> wood = flags.Double("wood-boxes", s->appearance.wood_like_probability);
  if (!wood.ok()) return wood.status();
  s->appearance.wood_like_probability = *wood;
  if (std::string error; !s->appearance.IsValid(&error))
    return Status::InvalidArgument("--wood-boxes: " + error);
  return Status::Ok();
}

StatusOr<Settings> SettingsFromFlags(const CommandLine& flags) {
  Settings s;
  PALLETDOCK_RETURN_IF_ERROR(ReadSceneFlags(flags, &s));
  PALLETDOCK_RETURN_IF_ERROR(ReadScannerAndModelFlags(flags, &s));
  PALLETDOCK_RETURN_IF_ERROR(ReadImageFlags(flags, &s));
  if (std::string error; !s.generator.IsValid(&error))
    return Status::InvalidArgument("scene options: " + error);
  if (Status fits = CheckModelForKind(s.kind, *s.generator.model); !fits.ok())
    return fits.WithContext("--kind");
  return s;
}

Status WriteFile(const std::filesystem::path& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << text << '\n';
  file.close();
  if (!file) return Status::Internal(path.string() + ": could not write the file");
  return Status::Ok();
}

std::string FileStem(long long index) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "scene-%04lld", index);
  return buffer;
}

std::string Describe(const GeneratedScene& g) {
  char buffer[160];
  if (g.pallets.empty()) return "no pallet";
  const Pose2d& p = g.pallets.front();
  std::snprintf(buffer, sizeof(buffer), "pallet at (%.3f m, %.3f m, %.1f deg)", p.x, p.y,
                RadToDeg(p.theta));
  std::string text = buffer;
  if (g.pallets.size() > 1) text += " +" + std::to_string(g.pallets.size() - 1) + " more";
  text += ", ";
  text += LocalizeVerdictName(g.verdict);
  if (g.entry_face && g.verdict == LocalizeVerdict::kPickable) {
    text += " at its ";
    text += EntryFaceName(*g.entry_face);
    text += " face";
  }
  return text;
}

// One scene: generate, simulate, write request and truth.
Status WriteScene(const Settings& s, long long index, std::uint64_t seed) {
  const StatusOr<GeneratedScene> generated = GenerateScene(s.kind, seed, s.generator);
  if (!generated.ok()) return generated.status();
  StatusOr<std::vector<LaserScan>> scans = SimulateScans(
      generated->scene, s.generator.scanner, s.scans, Rng::Derive(seed, kScanNoiseStream));
  if (!scans.ok()) return scans.status();

  LocalizeRequest request;
  request.scans = std::move(scans).value();
  request.prior = generated->prior;
  request.search = generated->search;

  const std::filesystem::path dir(s.out);
  const std::filesystem::path request_path = dir / (FileStem(index) + ".json");
  const std::filesystem::path truth_path = dir / (FileStem(index) + ".truth.json");
  if (Status st = WriteFile(request_path, LocalizeRequestToJson(request, s.model_name)); !st.ok())
    return st;
  if (Status st = WriteFile(
          truth_path, SceneTruthToJson(SceneKindName(s.kind), seed, s.model_name,
                                       s.generator.scanner.name, generated->pallets,
                                       SceneExpectation{generated->verdict, generated->entry_face,
                                                        generated->entry_pose}));
      !st.ok())
    return st;
  if (s.image) {
    // The camera renderer and the calibration file are the same for every
    // scene: the truck's camera does not move.
    static const StatusOr<CameraRenderer> renderer =
        CameraRenderer::Create(SimulatedForkliftCamera());
    if (!renderer.ok()) return renderer.status();
    const StatusOr<RenderedImage> image =
        renderer->Render(generated->scene, DrawAppearance(generated->scene, seed, s.appearance),
                         s.lighting, Rng::Derive(seed, kImageNoiseStream));
    if (!image.ok()) return image.status();
    const std::filesystem::path image_path = dir / (FileStem(index) + ".png");
    if (!cv::imwrite(image_path.string(), image->bgr))
      return Status::Internal(image_path.string() + ": could not write the image");
    PALLETDOCK_RETURN_IF_ERROR(
        WriteFile(dir / "calib.json", CalibrationToJson(renderer->calibration())));
  }
  std::printf("wrote %s and %s (%s, seed %llu, %d scans, %s)\n", request_path.string().c_str(),
              truth_path.string().c_str(), SceneKindName(s.kind),
              static_cast<unsigned long long>(seed), s.scans, Describe(*generated).c_str());
  return Status::Ok();
}

}  // namespace

int RunSimulateScan(const std::vector<std::string>& args) {
  CommandLine flags;
  if (const std::optional<int> done = ParseCommandLine(SimulateScanSpec(), args, &flags))
    return *done;
  if (!flags.positional().empty()) {
    std::fprintf(stderr, "palletctl simulate-scan: unexpected argument '%s' (see --help)\n",
                 flags.positional().front().c_str());
    return kExitBadInput;
  }
  const StatusOr<Settings> settings = SettingsFromFlags(flags);
  if (!settings.ok()) {
    std::fprintf(stderr, "palletctl simulate-scan: %s\n", settings.status().message().c_str());
    return kExitBadInput;
  }

  std::error_code error;
  std::filesystem::create_directories(settings->out, error);
  if (error) {
    std::fprintf(stderr, "palletctl simulate-scan: %s: cannot create the directory: %s\n",
                 settings->out.c_str(), error.message().c_str());
    return kExitFailure;
  }
  for (long long i = 0; i < settings->count; ++i) {
    const Status status =
        WriteScene(*settings, i + 1, settings->seed + static_cast<std::uint64_t>(i));
    if (!status.ok()) {
      std::fprintf(stderr, "palletctl simulate-scan: %s\n", status.message().c_str());
      return status.code() == StatusCode::kInvalidArgument ? kExitBadInput : kExitFailure;
    }
  }
  return kExitOk;
}

}  // namespace palletdock::palletctl
