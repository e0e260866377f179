// palletctl model fit: estimates a site's real pallet geometry from scans.
#include <cstdio>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "client/palletctl/command_line.h"
#include "client/palletctl/commands.h"
#include "core/localize/localizer.h"
#include "core/localize/site_model_fit.h"
#include "core/model/model_deviation.h"
#include "proto/convert/json_io.h"
#include "proto/convert/model_adapter.h"
#include "proto/convert/request_files.h"

namespace palletdock::palletctl {
namespace {

// The command line of `palletctl model fit`: its flags, their help and defaults.
CommandSpec FitSpec() {
  return {
      "model fit",
      "usage: palletctl model fit --out MODEL.json [--model NAME|FILE] [--name NAME] [--seed N]\n"
      "                           [--range-sigma M] REQUEST.json...\n"
      "\n"
      "Estimates the real block layout of a site's pallets from a few localize requests\n"
      "that each have one of them in view (a prior is optional: without one the pallet is\n"
      "detected), and writes it as a pallet model file: palletctl localize --model FILE,\n"
      "palletctl dock --model FILE, a request file's \"model\", and palletdockd --model-file\n"
      "FILE (config key models.files), after which calls name it by its name (localize\n"
      "--server --model NAME). Real pallets stand centimetres off their drawing\n"
      "(rows behind the front face deeper, blocks across the face wider apart); a model\n"
      "fitted to the site's own pallets leaves the acceptance test its whole tolerance for\n"
      "the scanner's noise. Give scans of several pallets, from several places.\n"
      "\n",
      {
          {"out", "MODEL.json", "the model file to write (JSON, docs/formats.md)"},
          {"model", "NAME|FILE", "the model to start from", "the first request's model"},
          {"name", "NAME", "the fitted model's name", "the start model's name + '-site'"},
          {"seed", "N", "seed of the randomised search, an integer >= 0",
           std::to_string(LocalizerOptions().seed)},
          {"range-sigma", "M", "the scanner's range standard uncertainty, metres",
           cli::FormatNumber(LocalizerOptions().range_sigma)},
      },
      "\n"
      "Prints how many requests had a pallet accepted before and after, and the\n"
      "deviation found. Exit status: 0 on success, 2 for bad input (the message names the\n"
      "file and field) or too few pallets found, 1 for other failures.\n"};
}

int Fail(int status, const std::string& message) {
  std::fprintf(stderr, "palletctl model fit: %s\n", message.c_str());
  return status;
}

int RunFit(const std::vector<std::string>& args) {
  CommandLine flags;
  const CommandSpec spec = FitSpec();
  if (const std::optional<int> done = ParseCommandLine(spec, args, &flags)) return *done;
  if (!flags.Has("out")) return Fail(kExitBadInput, "--out MODEL.json is required");
  if (flags.positional().empty()) return Fail(kExitBadInput, "no request files given");
  LocalizerOptions options;
  const StatusOr<long long> seed = flags.Integer("seed", static_cast<long long>(options.seed));
  if (!seed.ok()) return Fail(kExitBadInput, seed.status().message());
  if (*seed < 0) return Fail(kExitBadInput, "--seed: must be >= 0");
  options.seed = static_cast<std::uint64_t>(*seed);
  const StatusOr<double> sigma = flags.Double("range-sigma", options.range_sigma);
  if (!sigma.ok()) return Fail(kExitBadInput, sigma.status().message());
  if (!(*sigma > 0.0 && *sigma < 0.5))
    return Fail(kExitBadInput, "--range-sigma: must be in (0, 0.5) metres");
  options.range_sigma = *sigma;

  std::vector<LocalizeRequest> requests;
  std::optional<PalletModel> base;
  std::string base_name;
  if (flags.Has("model")) {
    StatusOr<PalletModel> model = ResolveModel(*flags.Value("model"));
    if (!model.ok()) return Fail(kExitBadInput, model.status().WithContext("--model").message());
    base = *model;
  }
  for (const std::string& path : flags.positional()) {
    StatusOr<LocalizeFile> file = ReadLocalizeRequestFile(path);
    if (!file.ok()) return Fail(kExitBadInput, file.status().message());
    if (!base) base = file->model;
    requests.push_back(*file->request);
  }
  const std::string name = flags.Value("name").value_or(base->name() + "-site");
  const Localizer localizer(options);
  const int total = static_cast<int>(requests.size());
  StatusOr<SiteModelFit> fit = FitSiteModel(
      localizer, requests, *base, name, SiteModelFitOptions{}, [&](int round, int index) {
        if (index + 1 != total) return;
        if (round < SiteModelFitOptions{}.rounds)
          std::fprintf(stderr, "palletctl model fit: round %d: %d requests localized\n", round + 1,
                       total);
        else
          std::fprintf(stderr, "palletctl model fit: fitted model checked on %d requests\n", total);
      });
  if (!fit.ok()) {
    const bool bad = fit.status().code() == StatusCode::kInvalidArgument ||
                     fit.status().code() == StatusCode::kFailedPrecondition;
    return Fail(bad ? kExitBadInput : kExitFailure, fit.status().message());
  }
  const std::string json = MessageToJson(ModelToProto(fit->model));
  std::ofstream out(*flags.Value("out"));
  out << json << "\n";
  out.close();
  if (!out) return Fail(kExitFailure, *flags.Value("out") + ": cannot be written (--out)");

  std::string rows;
  for (size_t r = 1; r < fit->deviation.row_offsets.size(); ++r) {
    char buffer[32];
    std::snprintf(buffer, sizeof(buffer), "%s%+.3f", rows.empty() ? "" : ", ",
                  fit->deviation.row_offsets[r]);
    rows += buffer;
  }
  std::printf(
      "model '%s' fitted from %d requests: a pallet accepted in %d on '%s', in %d on '%s'\n"
      "rows behind the front face moved by [%s] m along x; blocks across the face at %+.1f %% "
      "of their spacing; blocks %+.0f %% in size\nwritten to %s\n",
      name.c_str(), fit->requests, fit->accepted_before, base->name().c_str(), fit->accepted_after,
      name.c_str(), rows.empty() ? "none" : rows.c_str(), 100.0 * fit->deviation.width_scale,
      100.0 * fit->deviation.block_scale, flags.Value("out")->c_str());
  return kExitOk;
}

}  // namespace

int RunModel(const std::vector<std::string>& args) {
  if (!args.empty() && args[0] == "fit") return RunFit({args.begin() + 1, args.end()});
  const bool help = !args.empty() && (args[0] == "--help" || args[0] == "-h");
  std::fprintf(help ? stdout : stderr, "%s%s",
               help ? "" : "palletctl model: give a sub-command\n\n", Usage(FitSpec()).c_str());
  return help ? kExitOk : kExitBadInput;
}

}  // namespace palletdock::palletctl
