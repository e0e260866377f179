#include "server/server_options.h"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <thread>

#include "core/cli/command_line.h"
#include "core/common/option_checks.h"
#include "palletdock/v1/server_config.pb.h"
#include "proto/convert/colour_model_adapter.h"
#include "proto/convert/json_io.h"
#include "server/server_settings.h"

namespace palletdock::server {
namespace {

// Reads the config file `file` into `options` (without the lists and files
// it names: ParseServerCommandLine's).
Status ReadConfigFile(const std::string& file, v1::ServerConfig* config, ServerOptions* options) {
  StatusOr<std::string> text = ReadTextFile(file, kMaxJsonFileBytes);
  if (!text.ok()) return text.status().WithContext(file);
  if (Status s = JsonToMessage(*text, config); !s.ok()) {
    // The config's keys are documented with the server, not the file formats.
    std::string message = s.message();
    const std::string formats = "see docs/formats.md for the fields of this file";
    if (const size_t at = message.find(formats); at != std::string::npos)
      message.replace(at, formats.size(),
                      "palletdockd --help and docs/operations.md list the config keys");
    return Status(s.code(), message).WithContext(file);
  }
  PALLETDOCK_RETURN_IF_ERROR(CheckConfigJsonTypes(*text).WithContext(file));
  return ApplyServerConfig(*config, options).WithContext(file);
}

}  // namespace

bool CheckListenAddress(const std::string& address, const std::string& field, bool allow_unix,
                        std::string* error) {
  const std::string what = field + ": '" + address + "'";
  if (address.empty()) return OptionError(error, field + ": empty; give HOST:PORT");
  if (allow_unix && (address.rfind("unix:", 0) == 0 || address.rfind("unix-abstract:", 0) == 0))
    return address.find(':') + 1 < address.size() ||
           OptionError(error, what + " names no socket path");
  std::string host, port;
  if (address[0] == '[') {
    const size_t close = address.find(']');
    if (close == std::string::npos) return OptionError(error, what + " has '[' but no ']'");
    host = address.substr(0, close + 1);
    if (close + 1 >= address.size() || address[close + 1] != ':')
      return OptionError(error, what + " has no port; give [V6]:PORT (port 0 picks a free one)");
    port = address.substr(close + 2);
  } else {
    const size_t colon = address.rfind(':');
    if (colon == std::string::npos)
      return OptionError(error, what + " has no port; give HOST:PORT (port 0 picks a free one)");
    host = address.substr(0, colon);
    port = address.substr(colon + 1);
    if (host.find(':') != std::string::npos)
      return OptionError(error, what + ": write an IPv6 host in brackets, [V6]:PORT");
  }
  if (host.empty() || host == "[]")
    return OptionError(error,
                       what + " has no host; give HOST:PORT (0.0.0.0:PORT for every interface)");
  for (char c : host) {
    if (std::isspace(static_cast<unsigned char>(c)) || !std::isprint(static_cast<unsigned char>(c)))
      return OptionError(error, field + ": the host holds spaces or control characters");
  }
  if (port.empty() || port.size() > 5 ||
      port.find_first_not_of("0123456789") != std::string::npos || std::stoi(port) > 65535)
    return OptionError(error, what + ": the port must be a number in [0, 65535]");
  return true;
}

bool IsLoopbackAddress(const std::string& listen) {
  if (listen.rfind("unix:", 0) == 0 || listen.rfind("unix-abstract:", 0) == 0) return true;
  const size_t colon = listen.rfind(':');
  const std::string host = colon == std::string::npos ? listen : listen.substr(0, colon);
  if (host == "localhost" || host == "[::1]") return true;
  // 127.0.0.0/8, written as a dotted quad.
  if (host.rfind("127.", 0) != 0) return false;
  int dots = 0;
  for (char ch : host) {
    if (ch == '.')
      ++dots;
    else if (ch < '0' || ch > '9')
      return false;
  }
  return dots == 3;
}

int ServerOptions::EffectiveWorkers() const {
  if (workers > 0) return workers;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? static_cast<int>(cores) : 1;
}

int ServerOptions::EffectiveQueueCapacity() const {
  return queue_capacity >= 0 ? queue_capacity : 4 * EffectiveWorkers();
}

bool ServerOptions::IsValid(std::string* error) const {
  if (!CheckListenAddress(listen, "listen (--listen)", true, error)) return false;
  if (!metrics.empty() && !CheckListenAddress(metrics, "metrics (--metrics)", false, error))
    return false;
  if (!CheckServerRanges(*this, error)) return false;
  if (tls.enabled() != !tls.key_file.empty())
    return OptionError(error, tls.enabled()
                                  ? "tls.key_file (--tls-key): missing; tls.cert_file needs it"
                                  : "tls.cert_file (--tls-cert): missing; tls.key_file needs it");
  if (tls.mutual() && !tls.enabled())
    return OptionError(error,
                       "tls.client_ca_file (--tls-client-ca): mutual TLS needs tls.cert_file and "
                       "tls.key_file (--tls-cert, --tls-key) too");
  if (!tls.enabled() && !allow_insecure_plaintext && !IsLoopbackAddress(listen))
    return OptionError(error,
                       "listen: " + listen +
                           " is not a loopback address and TLS is off: give tls.cert_file and "
                           "tls.key_file (--tls-cert, --tls-key), or allow_insecure_plaintext "
                           "(--allow-insecure-plaintext) on a network you trust");
  for (const auto& [name, limit] :
       {std::pair<const char*, RateLimit>{"requests", rate_limits.requests},
        {"stream_messages", rate_limits.stream_messages}}) {
    if (limit.enabled() && limit.burst < 1.0)
      return OptionError(error, std::string("rate_limits.") + name +
                                    "_burst: must be >= 1 when rate_limits." + name +
                                    "_per_second is not 0");
  }
  if (limits.max_image_memory_bytes < limits.max_session_image_bytes)
    return OptionError(error,
                       "limits.max_image_memory_bytes: must be >= limits.max_session_image_bytes");
  std::string sub;
  if (!localizer.IsValid(&sub)) return OptionError(error, "localizer." + sub);
  return docking.IsValid(error);
}

StatusOr<ServerCommandLine> ParseServerCommandLine(const std::vector<std::string>& args) {
  ServerCommandLine result;
  std::vector<std::string> spelled = args;
  for (std::string& arg : spelled) {
    if (arg == "-h") arg = "--help";
  }
  StatusOr<cli::CommandLine> flags =
      cli::CommandLine::Parse(spelled, ServerFlags(), /*stop_at_help=*/true);
  if (!flags.ok()) return flags.status();
  if (flags->Has("help")) {
    result.help = true;
    return result;
  }
  if (flags->Has("print-config-table")) {
    result.print_config_table = true;
    return result;
  }
  if (!flags->positional().empty())
    return Status::InvalidArgument("unexpected argument '" + flags->positional().front() + "'");
  ServerOptions& options = result.options;
  for (const std::string& file : flags->Values("config")) {
    v1::ServerConfig config;
    PALLETDOCK_RETURN_IF_ERROR(ReadConfigFile(file, &config, &options));
    if (config.vision().has_colour_model_file()) {
      StatusOr<ColourModel> colour = ReadColourModelFile(options.colour_model_file);
      if (!colour.ok())
        return colour.status().WithContext("vision.colour_model_file").WithContext(file);
      options.colour_model = std::move(colour).value();
    }
    for (int i = 0; i < config.models().files_size(); ++i) {
      std::filesystem::path path(config.models().files(i));
      if (path.is_relative()) path = std::filesystem::path(file).parent_path() / path;
      if (Status s = AddSiteModel(path.string(), &options.site_models); !s.ok())
        return s.WithContext("models.files[" + std::to_string(i) + "]").WithContext(file);
      options.model_files.push_back(path.string());
    }
  }
  for (const cli::Flag& flag : ServerFlags()) {
    if (!flags->Has(flag.name)) continue;
    PALLETDOCK_RETURN_IF_ERROR(ApplyServerFlag(*flags, flag.name, &options));
  }
  for (const std::string& path : flags->Values("model-file")) {
    if (Status s = AddSiteModel(path, &options.site_models); !s.ok())
      return s.WithContext("--model-file");
    options.model_files.push_back(path);
  }
  if (std::string error; !options.IsValid(&error)) return Status::InvalidArgument(error);
  return result;
}

}  // namespace palletdock::server
