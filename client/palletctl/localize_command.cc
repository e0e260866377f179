// palletctl localize: runs the localizer on request files (docs/formats.md).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <opencv2/imgcodecs.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "client/lib/palletdock_client.h"
#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "client/palletctl/localize_plot.h"
#include "client/palletctl/tls_flags.h"
#include "client/palletctl/vision_flags.h"
#include "core/geometry/angle.h"
#include "core/localize/localizer.h"
#include "core/model/builtin_models.h"
#include "core/vision/colour_point_filter.h"
#include "core/vision/vision_localization.h"
#include "proto/convert/calibration_adapter.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/localize_adapter.h"
#include "proto/convert/model_adapter.h"
#include "proto/convert/pose_adapter.h"
#include "proto/convert/request_files.h"

namespace palletdock::palletctl {
namespace {

// The command line of `palletctl localize`: its flags, their help and
// defaults.
CommandSpec LocalizeSpec() {
  const LocalizerOptions defaults;
  return {"localize",
          "usage: palletctl localize (--local | --server HOST:PORT) [--json] [--seed N] "
          "[--range-sigma M]\n"
          "                          [--monte-carlo N] [--model NAME|FILE]\n"
          "                          [--image FILE | --image-dir DIR] [--calib FILE]\n"
          "                          [--colour-model FILE] [--plot FILE.png | --plot-dir DIR]\n"
          "                          REQUEST.json...\n"
          "\n"
          "Finds the pallet in each request file (docs/formats.md, \"Localize request\") and\n"
          "prints one result per file, in the order given.\n"
          "\n",
          {
              {"local", "", "run the localizer in this process"},
              {"server", "HOST:PORT",
               "ask a palletdockd server; the same seed gives the same answers as --local "
               "(model files are read here and sent)"},
              {"json", "",
               "one JSON line per file (docs/formats.md, \"Localize result\") instead of a table"},
              {"seed", "N",
               "seed of the randomised search, an integer >= 0: the same seed gives the same "
               "answer",
               std::to_string(defaults.seed)},
              {"range-sigma", "M", "the scanner's range standard uncertainty, metres",
               cli::FormatNumber(defaults.range_sigma)},
              {"model", "NAME|FILE",
               "the pallet model of every request instead of the file's \"model\": a built-in "
               "name, a model file (palletctl model fit writes one; sent inline to a server), or, "
               "with --server, the name of a site model of the server (palletdockd --model-file, "
               "config key models.files)"},
              {"monte-carlo", "N",
               "report a Monte Carlo covariance from N (a count) perturbed re-fits instead of the "
               "analytic one"},
              {"image", "FILE",
               "colour image (PNG or JPEG) taken with the scans (also with --server): the laser "
               "returns that do not fall on pallet-coloured pixels are removed before the fit; "
               "applies to every request"},
              {"image-dir", "DIR", "as --image, DIR/STEM.png (or .jpg) for REQUEST STEM.json"},
              {"calib", "FILE", "camera calibration (JSON, docs/formats.md), needed with an image"},
              {"plot", "FILE.png",
               "draw the localization: scan points, the fitted (or best rejected) model, the "
               "ray-cast test's simulated points matched and unmatched, covariance, prior and "
               "window, verdict (one request only)"},
              {"plot-dir", "DIR", "as --plot, DIR/STEM.png for each REQUEST STEM.json"},
              ColourModelFlag(),
          },
          "\n"
          "Exit status: 0 when every request was answered (accepted or not), 2 for bad\n"
          "input (the message names the file and field), 1 for other failures.\n"};
}

// One row of the table for people.
struct Row {
  std::string file;
  std::string accepted;
  std::string x, y, theta_deg, match, ms;
  std::string reason;
};

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

Row MakeRow(const std::string& file, const LocalizeResult& result) {
  Row row;
  row.file = file;
  row.ms = Format("%.1f", result.diagnostics.elapsed_seconds * 1e3);
  if (result.accepted && !result.pallets.empty()) {
    const LocalizedPallet& best = result.pallets.front();
    row.accepted = "yes";
    row.x = Format("%.3f", best.pose.x);
    row.y = Format("%.3f", best.pose.y);
    row.theta_deg = Format("%.2f", RadToDeg(best.pose.theta));
    row.match = Format("%.2f", best.match_ratio);
    if (best.entry_face != EntryFace::kShort)
      row.reason = "entered at its " + std::string(EntryFaceName(best.entry_face)) + " face";
    if (result.pallets.size() > 1)
      row.reason += (row.reason.empty() ? "+" : "; +") + std::to_string(result.pallets.size() - 1) +
                    " more pallet(s)";
  } else {
    row.accepted = result.verdict == LocalizeVerdict::kBlocked         ? "blocked"
                   : result.verdict == LocalizeVerdict::kNoEntryInView ? "no entry"
                                                                       : "no";
    row.x = row.y = row.theta_deg = row.match = "-";
    row.reason = result.reason;
    if (result.best_rejected) {
      const RejectedCandidate& c = *result.best_rejected;
      std::string blocks;
      for (const int b : c.blocks_matched)
        blocks += (blocks.empty() ? "" : ",") + std::to_string(b);
      char buffer[160];
      std::snprintf(buffer, sizeof(buffer),
                    " [best rejected: x %.3f m, y %.3f m, theta %.2f deg, match %.2f, blocks "
                    "matched %s]",
                    c.pose.x, c.pose.y, RadToDeg(c.pose.theta), c.match_ratio,
                    blocks.empty() ? "none" : blocks.c_str());
      row.reason += buffer;
    }
  }
  return row;
}

void PrintTable(const std::vector<Row>& rows) {
  const Row header{"file", "accepted", "x [m]", "y [m]", "theta [deg]", "match", "ms", "reason"};
  auto width = [&](std::string Row::*field) {
    size_t w = (header.*field).size();
    for (const Row& r : rows) w = std::max(w, (r.*field).size());
    return static_cast<int>(w);
  };
  const int wf = width(&Row::file), wa = width(&Row::accepted), wx = width(&Row::x),
            wy = width(&Row::y), wt = width(&Row::theta_deg), wm = width(&Row::match),
            wms = width(&Row::ms);
  auto print = [&](const Row& r) {
    std::printf("%-*s  %-*s  %*s  %*s  %*s  %*s  %*s  %s\n", wf, r.file.c_str(), wa,
                r.accepted.c_str(), wx, r.x.c_str(), wy, r.y.c_str(), wt, r.theta_deg.c_str(), wm,
                r.match.c_str(), wms, r.ms.c_str(), r.reason.c_str());
  };
  print(header);
  for (const Row& r : rows) print(r);
}

StatusOr<LocalizerOptions> OptionsFromFlags(const CommandLine& flags) {
  LocalizerOptions options;
  const StatusOr<long long> seed = flags.Integer("seed", static_cast<long long>(options.seed));
  if (!seed.ok()) return seed.status();
  if (*seed < 0) return Status::InvalidArgument("--seed: must be >= 0");
  options.seed = static_cast<std::uint64_t>(*seed);
  const StatusOr<double> sigma = flags.Double("range-sigma", options.range_sigma);
  if (!sigma.ok()) return sigma.status();
  // As simulate-scan's --range-noise: a standard uncertainty of a metre or
  // more is millimetres or centimetres typed for metres.
  if (!(*sigma > 0.0 && *sigma < 1.0))
    return Status::InvalidArgument("--range-sigma: must be in (0, 1) metres (0.01 is typical)");
  options.range_sigma = *sigma;
  if (flags.Has("monte-carlo")) {
    const StatusOr<long long> samples = flags.Integer("monte-carlo", 0);
    if (!samples.ok()) return samples.status();
    if (*samples < 2 || *samples > 100000)
      return Status::InvalidArgument("--monte-carlo: the number of samples must be in [2, 100000]");
    options.uncertainty.monte_carlo = true;
    options.uncertainty.monte_carlo_samples = static_cast<int>(*samples);
  }
  if (std::string error; !options.IsValid(&error))
    return Status::InvalidArgument("localizer options: " + error);
  return options;
}

// The server's answer as the localizer's result, so that both paths print
// alike. Diagnostics other than the time are not part of the printed result.
StatusOr<LocalizeResult> ResultFromReply(const v1::LocalizeReply& reply) {
  LocalizeResult result;
  const v1::LocalizeResult& r = reply.result();
  result.accepted = r.accepted();
  result.verdict = VerdictFromProto(r.verdict_code());
  result.reason = r.reason();
  result.diagnostics.elapsed_seconds = r.elapsed_ms() * 1e-3;
  result.diagnostics.filter_use = FilterUseFromName(r.vision());
  result.diagnostics.filter_fallback_reason = r.vision_fallback_reason();
  for (const v1::LocalizedPallet& p : r.pallets()) {
    LocalizedPallet pallet;
    const StatusOr<Pose2d> pose = PoseFromProto(p.pose());
    if (!pose.ok() || p.covariance_size() != 9)
      return Status::Internal("server answered a malformed pallet");
    pallet.pose = *pose;
    for (int i = 0; i < 9; ++i) pallet.covariance(i / 3, i % 3) = p.covariance(i);
    pallet.match_ratio = p.match_ratio();
    pallet.entry_face = EntryFaceFromName(p.entry_face()).value_or(EntryFace::kShort);
    pallet.deviation.row_offsets.assign(p.row_offsets().begin(), p.row_offsets().end());
    pallet.deviation.width_scale = p.width_scale();
    pallet.deviation.block_scale = p.block_scale();
    pallet.deviation.block_dx.assign(p.block_dx().begin(), p.block_dx().end());
    pallet.deviation.block_dy.assign(p.block_dy().begin(), p.block_dy().end());
    pallet.blocks_matched.assign(p.blocks_matched().begin(), p.blocks_matched().end());
    result.pallets.push_back(pallet);
  }
  if (r.has_best_rejected()) {
    const v1::RejectedCandidate& c = r.best_rejected();
    const StatusOr<Pose2d> pose = PoseFromProto(c.pose());
    if (!pose.ok()) return Status::Internal("server answered a malformed rejected candidate");
    RejectedCandidate candidate;
    candidate.pose = *pose;
    candidate.match_ratio = c.match_ratio();
    candidate.blocks_matched.assign(c.blocks_matched().begin(), c.blocks_matched().end());
    candidate.deviation.row_offsets.assign(c.row_offsets().begin(), c.row_offsets().end());
    candidate.deviation.width_scale = c.width_scale();
    candidate.deviation.block_scale = c.block_scale();
    candidate.deviation.block_dx.assign(c.block_dx().begin(), c.block_dx().end());
    candidate.deviation.block_dy.assign(c.block_dy().begin(), c.block_dy().end());
    candidate.reason = c.reason();
    candidate.entry_face = EntryFaceFromName(c.entry_face()).value_or(EntryFace::kShort);
    candidate.code = static_cast<RejectionCode>(c.code());
    result.best_rejected = candidate;
  }
  return result;
}

// Localizes one request file on the server: the request as the file holds it,
// its model inline unless built in, and the flags' seed and uncertainty.
// With a calibration, the image file's bytes go along as they are (PNG or
// JPEG) and the server runs the colour filter.
StatusOr<LocalizeResult> LocalizeOnServer(client::PalletdockClient& client,
                                          const LocalizeFile& file, const LocalizerOptions& options,
                                          const CameraCalibration* calibration,
                                          const std::string& image_path, const ColourModel* colour,
                                          bool site_model) {
  v1::LocalizeCall call;
  if (calibration != nullptr) {
    std::ifstream in(image_path, std::ios::binary);
    std::stringstream bytes;
    bytes << in.rdbuf();
    if (!in || bytes.str().empty())
      return Status::InvalidArgument(image_path + ": not a readable image");
    call.mutable_image()->set_data(bytes.str());
    *call.mutable_calibration() = CalibrationToProto(*calibration);
    if (colour) *call.mutable_colour_model() = ColourModelToProto(*colour);
  }
  *call.mutable_request() = RequestToProto(*file.request, file.model_name);
  // A site model goes by name: the server has the file.
  if (!site_model && !BuiltinModel(file.model_name).ok()) {
    call.mutable_request()->clear_model();
    *call.mutable_model_definition() = ModelToProto(file.model);
  }
  call.set_seed(options.seed);
  call.set_range_sigma(options.range_sigma);
  if (options.uncertainty.monte_carlo)
    call.set_monte_carlo_samples(options.uncertainty.monte_carlo_samples);
  v1::LocalizeReply reply;
  const grpc::Status status = client.Localize(call, &reply);
  if (status.error_code() == grpc::StatusCode::INVALID_ARGUMENT ||
      status.error_code() == grpc::StatusCode::NOT_FOUND)
    return Status::InvalidArgument(status.error_message());
  if (!status.ok())
    return Status::Internal("server: " + client::DescribeCallError(status, client.target()));
  StatusOr<LocalizeResult> result = ResultFromReply(reply);
  if (result.ok())
    result->diagnostics.points_removed_by_filter = reply.diagnostics().points_removed_by_filter();
  return result;
}

bool IsBadInput(const Status& status) {
  return status.code() == StatusCode::kInvalidArgument || status.code() == StatusCode::kNotFound;
}

// The image for a request: --image, or the request's stem in --image-dir.
StatusOr<std::string> ImagePathFor(const CommandLine& flags, const std::string& request_path) {
  if (const auto image = flags.Value("image")) return *image;
  const std::filesystem::path dir(*flags.Value("image-dir"));
  const std::string stem = std::filesystem::path(request_path).stem().string();
  for (const char* ext : {".png", ".jpg", ".jpeg"}) {
    if (std::filesystem::exists(dir / (stem + ext))) return (dir / (stem + ext)).string();
  }
  return Status::InvalidArgument(request_path + ": no image " + stem + ".png or .jpg in " +
                                 dir.string() + " (--image-dir)");
}

// The paper's colour filter (docs/method.md) for one request, from its image.
StatusOr<std::shared_ptr<const ColourPointFilter>> VisionFilterFor(
    const CommandLine& flags, const CameraCalibration& calibration, const ColourModel& colour,
    const std::string& request_path, const LocalizeFile& file) {
  const StatusOr<std::string> image_path = ImagePathFor(flags, request_path);
  if (!image_path.ok()) return image_path.status();
  const cv::Mat image = cv::imread(*image_path, cv::IMREAD_COLOR);
  if (image.empty()) return Status::InvalidArgument(*image_path + ": not a readable image");
  StatusOr<std::shared_ptr<ColourPointFilter>> filter =
      ColourPointFilter::Create(calibration, image, colour, ColourFilterOptions(), file.model,
                                file.request->prior, file.request->search);
  if (!filter.ok()) return filter.status().WithContext(*image_path);
  return std::shared_ptr<const ColourPointFilter>(*filter);
}

// The flag combinations `palletctl localize` refuses (an exit status, the
// message printed), and --plot-dir created; nullopt when they are fine.
std::optional<int> CheckLocalizeFlags(const CommandSpec& spec, const CommandLine& flags) {
  if (flags.Has("server") == flags.Has("local")) {
    std::fprintf(stderr,
                 "palletctl localize: give --local (the localizer in this process) or --server "
                 "HOST:PORT (see palletctl %s --help)\n",
                 spec.name);
    return kExitBadInput;
  }
  if (flags.positional().empty()) {
    std::fprintf(stderr, "palletctl localize: no request files given (see palletctl %s --help)\n",
                 spec.name);
    return kExitBadInput;
  }
  if (flags.Has("plot") && flags.Has("plot-dir")) {
    std::fprintf(stderr, "palletctl localize: give --plot FILE.png or --plot-dir DIR, not both\n");
    return kExitBadInput;
  }
  if (flags.Has("plot") && flags.positional().size() != 1) {
    std::fprintf(stderr,
                 "palletctl localize: --plot draws one request; with several use --plot-dir DIR\n");
    return kExitBadInput;
  }
  if (flags.Has("plot-dir")) {
    std::error_code error;
    std::filesystem::create_directories(*flags.Value("plot-dir"), error);
    if (error || !std::filesystem::is_directory(*flags.Value("plot-dir"))) {
      std::fprintf(stderr, "palletctl localize: --plot-dir: %s is not a directory we can write\n",
                   flags.Value("plot-dir")->c_str());
      return kExitBadInput;
    }
  }
  return std::nullopt;
}

// The camera calibration of --calib when images are given (none without
// them); INVALID_ARGUMENT for a flag combination that does not fit.
StatusOr<std::optional<CameraCalibration>> CalibrationFromFlags(const CommandLine& flags) {
  const bool vision = flags.Has("image") || flags.Has("image-dir");
  if (!vision && !flags.Has("calib")) return std::optional<CameraCalibration>();
  const char* problem = flags.Has("image") && flags.Has("image-dir")
                            ? "give --image or --image-dir, not both"
                        : !vision             ? "--calib needs --image or --image-dir"
                        : !flags.Has("calib") ? "--image and --image-dir need --calib FILE"
                                              : nullptr;
  if (problem) return Status::InvalidArgument(problem);
  StatusOr<CameraCalibration> read = ReadCalibrationFile(*flags.Value("calib"));
  if (!read.ok()) return read.status();
  // An intrinsics file (calibrate intrinsics) puts the camera at the LIDAR
  // looking along its x axis' normal: no laser point projects in front of
  // it, and the filter silently removes nothing.
  if (read->rotation.isIdentity() && read->translation.isZero() && !read->extrinsic_rms)
    std::fprintf(stderr,
                 "palletctl localize: warning: --calib %s has no LIDAR-to-camera extrinsics "
                 "(identity rotation, zero translation: an intrinsics-only file?); the colour "
                 "filter will remove nothing. Run palletctl calibrate extrinsics --intrinsics "
                 "%s ... for the file to use here\n",
                 flags.Value("calib")->c_str(), flags.Value("calib")->c_str());
  return std::optional<CameraCalibration>(std::move(read).value());
}

// What every request file of one run is localized with.
struct LocalizeSetup {
  explicit LocalizeSetup(const CommandLine& command_flags) : flags(command_flags) {}

  const CommandLine& flags;
  std::optional<CameraCalibration> calibration;
  ColourModel colour;
  LocalizerOptions options;
  // Built once and reused for every file, as a server holds one localizer
  // for all its requests: the same options and seed answer each file alike.
  std::optional<Localizer> localizer;
  mutable std::optional<client::PalletdockClient> server;  // a call is not const
  // --model: its name or path, and the model read from it (none for a
  // server's site model, which goes by name).
  std::string model_name;
  std::optional<PalletModel> model;
};

// Whether `text` names a file rather than a model: a path separator or a
// .json ending, or an existing file.
bool NamesModelFile(const std::string& text) {
  std::error_code error;
  return text.find('/') != std::string::npos ||
         (text.size() > 5 && text.compare(text.size() - 5, 5, ".json") == 0) ||
         std::filesystem::is_regular_file(text, error);
}

// --model into `setup`: a built-in name or a file, read here; with
// --server, another name is one of the server's site models.
Status ModelFromFlags(const CommandLine& flags, LocalizeSetup* setup) {
  if (!flags.Has("model")) return Status::Ok();
  const std::string name = *flags.Value("model");
  setup->model_name = name;
  if (flags.Has("server") && !name.empty() && !BuiltinModel(name).ok() && !NamesModelFile(name)) {
    if (flags.Has("plot") || flags.Has("plot-dir"))
      return Status::InvalidArgument("--model " + name +
                                     ": a site model of the server has no blocks here to draw; "
                                     "give its file to --model for --plot");
    return Status::Ok();
  }
  StatusOr<PalletModel> model = ResolveModel(name);
  if (!model.ok())
    return Status::InvalidArgument(
        "--model: " + model.status().message() +
        (flags.Has("local") ? "; a server's site model is known with --server only" : ""));
  setup->model = std::move(model).value();
  return Status::Ok();
}

// Localizes the request file `path` (here or on the server), draws its plot
// when asked and prints its JSON line, or adds its row to `rows`.
Status LocalizeOne(const LocalizeSetup& setup, const std::string& path, std::vector<Row>* rows) {
  const CommandLine& flags = setup.flags;
  LocalizeFileOptions read;
  read.model_given = !setup.model_name.empty();
  read.site_models = setup.server.has_value();  // the file may name one of the server's
  StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path, read);
  if (!file.ok()) return file.status();
  if (file->site_model && (flags.Has("plot") || flags.Has("plot-dir")))
    return Status::InvalidArgument("model: '" + file->model_name +
                                   "' is not built in nor a model file here (a site model of the "
                                   "server?): it has no blocks here to draw; name its file in "
                                   "\"model\" or give it to --model for --plot")
        .WithContext(path);
  for (const std::string& warning : file->warnings)
    std::fprintf(stderr, "palletctl localize: warning: %s: %s\n", path.c_str(), warning.c_str());
  if (!setup.model_name.empty()) {
    file->model_name = setup.model_name;
    if (setup.model) file->model = *setup.model;
  }
  const std::optional<CameraCalibration>& calibration = setup.calibration;
  std::string image_path;
  std::shared_ptr<const ColourPointFilter> vision_filter;
  if (calibration && setup.server) {
    const StatusOr<std::string> image = ImagePathFor(flags, path);
    if (!image.ok()) return image.status();
    image_path = *image;
  } else if (calibration) {
    StatusOr<std::shared_ptr<const ColourPointFilter>> filter =
        VisionFilterFor(flags, *calibration, setup.colour, path, *file);
    if (!filter.ok()) return filter.status();
    vision_filter = std::move(filter).value();
  }
  const StatusOr<LocalizeResult> result =
      setup.server
          ? LocalizeOnServer(*setup.server, *file, setup.options,
                             calibration ? &*calibration : nullptr, image_path,
                             flags.Has("colour-model") ? &setup.colour : nullptr,
                             (!setup.model_name.empty() && !setup.model) || file->site_model)
          : LocalizeWithVision(*setup.localizer, file->request, file->model, vision_filter);
  if (!result.ok()) return result.status().WithContext(path);
  if (flags.Has("plot") || flags.Has("plot-dir")) {
    const std::string png = flags.Has("plot")
                                ? *flags.Value("plot")
                                : (std::filesystem::path(*flags.Value("plot-dir")) /
                                   (std::filesystem::path(path).stem().string() + ".png"))
                                      .string();
    if (const Status drawn =
            WriteLocalizePlot(png, path, *file->request, file->model, *result, setup.options);
        !drawn.ok())
      return drawn.WithContext(flags.Has("plot") ? "--plot" : "--plot-dir");
  }
  if (flags.Has("json")) {
    std::printf("%s\n", LocalizeResultToJsonLine(path, *result).c_str());
    std::fflush(stdout);
  } else {
    rows->push_back(MakeRow(path, *result));
    if (calibration) {
      Row& row = rows->back();
      const std::string vision = VisionNote(*result);
      row.reason = row.reason.empty() ? vision : row.reason + "; " + vision;
    }
  }
  return Status::Ok();
}

}  // namespace

int RunLocalize(const std::vector<std::string>& args) {
  CommandLine flags;
  const CommandSpec spec = LocalizeSpec();
  if (const std::optional<int> done = ParseCommandLine(spec, args, &flags)) return *done;
  if (const std::optional<int> refused = CheckLocalizeFlags(spec, flags)) return *refused;
  auto fail = [](const Status& status, int exit_status) {
    std::fprintf(stderr, "palletctl localize: %s\n", status.message().c_str());
    return exit_status;
  };
  LocalizeSetup setup(flags);
  StatusOr<std::optional<CameraCalibration>> calibration = CalibrationFromFlags(flags);
  if (!calibration.ok())
    return fail(calibration.status(), calibration.status().code() == StatusCode::kInternal
                                          ? kExitFailure
                                          : kExitBadInput);
  setup.calibration = std::move(calibration).value();
  if (flags.Has("colour-model") && !setup.calibration)
    return fail(Status::InvalidArgument("--colour-model needs --image or --image-dir"),
                kExitBadInput);
  StatusOr<ColourModel> colour = ColourModelFromFlags(flags);
  if (!colour.ok()) return fail(colour.status(), kExitBadInput);
  setup.colour = std::move(colour).value();
  const StatusOr<LocalizerOptions> options = OptionsFromFlags(flags);
  if (!options.ok()) return fail(options.status(), kExitBadInput);
  setup.options = *options;
  setup.localizer.emplace(*options);
  if (const Status model = ModelFromFlags(flags, &setup); !model.ok())
    return fail(model, kExitBadInput);
  const StatusOr<client::TlsOptions> tls = TlsFromFlags(flags);
  if (!tls.ok()) return fail(tls.status(), kExitBadInput);
  if (flags.Has("server")) setup.server.emplace(*flags.Value("server"), *tls);

  bool bad_input = false;
  bool failure = false;
  std::vector<Row> rows;
  for (const std::string& path : flags.positional()) {
    if (const Status status = LocalizeOne(setup, path, &rows); !status.ok()) {
      std::fprintf(stderr, "palletctl localize: %s\n", status.message().c_str());
      (IsBadInput(status) ? bad_input : failure) = true;
    }
  }
  if (!flags.Has("json") && !rows.empty()) PrintTable(rows);
  if (failure) return kExitFailure;
  return bad_input ? kExitBadInput : kExitOk;
}

}  // namespace palletdock::palletctl
