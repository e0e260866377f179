#include "proto/convert/json_io.h"

#include <google/protobuf/descriptor.h>
#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>

#include <algorithm>
#include <cassert>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <system_error>
#include <utility>
#include <vector>

namespace palletdock {
namespace {

bool IsWordChar(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

// Lists whose nulls are no-return beams rather than something to drop.
bool IsBeamList(const std::string& key) { return key == "ranges" || key == "intensities"; }

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// The text after `marker` in `text` up to the next quote or the end.
std::string After(const std::string& text, const std::string& marker) {
  const size_t at = text.find(marker);
  if (at == std::string::npos) return "";
  const std::string rest = text.substr(at + marker.size());
  return rest.substr(0, rest.find('\''));
}

std::string JoinPath(const std::string& parent, const std::string& field) {
  if (parent.empty()) return field;
  return field.empty() ? parent : parent + "." + field;
}

// Protobuf 3.21 reports problems as "(scans[0].ranges[1]): invalid value ...",
// "(scans[0]) foo: Cannot find field." or "prior: Proto field is not
// repeating, ...", with its own type names. These become "field: problem"
// like every other palletdock error.
std::string TranslateParseError(const std::string& raw) {
  const std::string first_line = raw.substr(0, raw.find('\n'));
  const std::string kUnknown = ": Cannot find field.";
  if (EndsWith(first_line, kUnknown)) {
    std::string path = first_line.substr(0, first_line.size() - kUnknown.size());
    std::string parent;
    if (!path.empty() && path[0] == '(') {
      const size_t close = path.find(") ");
      if (close != std::string::npos) {
        parent = path.substr(1, close - 1);
        path = path.substr(close + 2);
      }
    }
    return JoinPath(parent, path) +
           ": unknown field (see docs/formats.md for the fields of this file)";
  }
  const std::string kNotList = ": Proto field is not repeating, cannot start list.";
  if (EndsWith(first_line, kNotList))
    return first_line.substr(0, first_line.size() - kNotList.size()) +
           ": expected a single value, not a list";
  if (first_line.find("Root element must be a message") != std::string::npos)
    return "malformed JSON: the top level must be an object {...}";

  std::string path, problem;
  bool has_path = false;
  if (!first_line.empty() && first_line[0] == '(' && first_line.find("):") != std::string::npos) {
    const size_t close = first_line.find("):");
    path = first_line.substr(1, close - 1);
    problem = first_line.substr(close + 2);
    has_path = true;
  } else if (first_line.rfind(": ", 0) == 0) {
    problem = first_line.substr(2);
    has_path = true;
  }
  if (has_path) {
    while (!problem.empty() && problem[0] == ' ') problem.erase(0, 1);
    const std::string kObject = "Starting an object on a scalar field for type ";
    if (problem.find(kObject) != std::string::npos)
      return (path.empty() ? After(problem, kObject) : path) + ": expected a value, not an object";
    const std::string kTwice = "Cannot set '";
    if (problem.find(kTwice) != std::string::npos)
      return JoinPath(path, After(problem, kTwice)) + ": given more than once";
    const size_t message_type = problem.find(" for type type.googleapis.com/");
    if (message_type != std::string::npos)
      problem = problem.substr(0, message_type) + " (expected an object)";
    for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
             {" for type TYPE_DOUBLE", " (expected a number)"},
             {" for type TYPE_STRING", " (expected a string)"},
             {" for type TYPE_BOOL", " (expected true or false)"},
             {" for type TYPE_UINT64", " (expected a non-negative integer)"}}) {
      const size_t at = problem.find(from);
      if (at != std::string::npos) problem.replace(at, from.size(), to);
    }
    return (path.empty() ? "(top level)" : path) + ": " + problem;
  }

  // Syntax errors: protobuf adds the text around the error and a caret line.
  std::string message = "malformed JSON: " + first_line;
  std::istringstream lines(raw);
  std::string line, context;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    if (!line.empty() && line.find_first_not_of(" ^") != std::string::npos) context = line;
  }
  if (!context.empty()) message += " near '" + context + "'";
  return message;
}

Status ParseQuoted(const std::string& quoted, google::protobuf::Message* message);

// Protobuf's JSON parser goes on after a problem and reports the LAST one
// it met, so a field that every scan has but the format lacks was reported
// in the last scan ("scans[9].header"). When `error` is inside element K > 0
// of a repeated message field, this parses elements 0..K-1 alone and returns
// the first one's error, named by its own index; nullopt when none fails.
std::optional<Status> FirstFailingElement(const std::string& quoted,
                                          const google::protobuf::Message& message,
                                          const std::string& error) {
  const size_t open = error.find('[');
  const size_t close = error.find(']');
  if (open == std::string::npos || close == std::string::npos || close < open + 2 ||
      error.find_first_of(". :") < open)
    return std::nullopt;
  const std::string name = error.substr(0, open);
  const std::string digits = error.substr(open + 1, close - open - 1);
  if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 6)
    return std::nullopt;
  const int failing = std::stoi(digits);
  const google::protobuf::FieldDescriptor* field = message.GetDescriptor()->FindFieldByName(name);
  if (failing == 0 || field == nullptr || !field->is_repeated() ||
      field->cpp_type() != google::protobuf::FieldDescriptor::CPPTYPE_MESSAGE)
    return std::nullopt;
  google::protobuf::Value root;
  if (!google::protobuf::util::JsonStringToMessage(quoted, &root).ok()) return std::nullopt;
  const auto& fields = root.struct_value().fields();
  const auto list = fields.find(name);
  if (list == fields.end() || !list->second.has_list_value()) return std::nullopt;
  const auto& elements = list->second.list_value().values();
  const google::protobuf::Message* prototype =
      message.GetReflection()->GetMessageFactory()->GetPrototype(field->message_type());
  for (int i = 0; i < failing && i < elements.size(); ++i) {
    std::string element;
    if (!google::protobuf::util::MessageToJsonString(elements[i], &element).ok())
      return std::nullopt;
    std::unique_ptr<google::protobuf::Message> scratch(prototype->New());
    if (Status s = ParseQuoted(element, scratch.get()); !s.ok())
      return Status::InvalidArgument(name + "[" + std::to_string(i) + "]" +
                                     (s.message().rfind("(top level): ", 0) == 0
                                          ? ": " + s.message().substr(13)
                                          : "." + s.message()));
  }
  return std::nullopt;
}

// JsonToMessage after QuoteNonFiniteNumbers.
Status ParseQuoted(const std::string& quoted, google::protobuf::Message* message) {
  google::protobuf::util::JsonParseOptions options;
  options.ignore_unknown_fields = false;
  const auto status = google::protobuf::util::JsonStringToMessage(quoted, message, options);
  if (status.ok()) return Status::Ok();
  const std::string error = TranslateParseError(std::string(status.message()));
  if (std::optional<Status> first = FirstFailingElement(quoted, *message, error)) return *first;
  return Status::InvalidArgument(error);
}

// The first word outside strings that spells a non-finite number in a way
// JSON and its readers do not (inf, -inf, .inf, nan, INF, ...), with its line
// (from 1); nullopt when there is none. Protobuf's syntax error on one quotes
// the rewritten text, which is not what the file says.
std::optional<std::pair<std::string, int>> UnreadableNonFinite(std::string_view json) {
  int line = 1;
  size_t i = 0;
  while (i < json.size()) {
    const char c = json[i];
    if (c == '\n') ++line;
    if (c == '"') {
      ++i;
      while (i < json.size() && json[i] != '"') i += (json[i] == '\\') ? 2 : 1;
      ++i;
      continue;
    }
    if (std::isalpha(static_cast<unsigned char>(c))) {
      size_t start = i;
      while (start > 0 &&
             (json[start - 1] == '-' || json[start - 1] == '+' || json[start - 1] == '.'))
        --start;
      size_t end = i;
      while (end < json.size() && IsWordChar(json[end])) ++end;
      std::string word(json.substr(i, end - i));
      std::string lower = word;
      for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
      const std::string spelled(json.substr(start, end - start));
      const bool accepted = spelled == "NaN" || spelled == "Infinity" || spelled == "-Infinity";
      if (!accepted && (lower == "inf" || lower == "infinity" || lower == "nan"))
        return std::pair{spelled, line};
      i = end;
      continue;
    }
    ++i;
  }
  return std::nullopt;
}

}  // namespace

std::string QuoteNonFiniteNumbers(std::string_view json) {
  std::string out;
  out.reserve(json.size() + json.size() / 8);
  // For every open '[' or '{': true when it is a beam list.
  std::vector<bool> containers;
  std::string last_string;  // the most recent string token, a key if ':' follows
  std::string pending_key;  // the key whose value comes next
  size_t i = 0;
  while (i < json.size()) {
    const char c = json[i];
    if (c == '"') {
      const size_t start = i++;
      while (i < json.size() && json[i] != '"') i += (json[i] == '\\') ? 2 : 1;
      const size_t close = std::min(i, json.size());
      last_string = std::string(json.substr(start + 1, close - start - 1));
      i = std::min(close + 1, json.size());
      out.append(json.substr(start, i - start));
      continue;
    }
    if (c == ':') {
      pending_key = last_string;
    } else if (c == '[') {
      containers.push_back(IsBeamList(pending_key));
      pending_key.clear();
    } else if (c == '{') {
      containers.push_back(false);
      pending_key.clear();
    } else if (c == ']' || c == '}') {
      if (!containers.empty()) containers.pop_back();
    } else if (c == ',') {
      pending_key.clear();
    } else if (std::isalpha(static_cast<unsigned char>(c)) ||
               (c == '-' && i + 1 < json.size() && json[i + 1] == 'I')) {
      size_t end = i + 1;
      while (end < json.size() && IsWordChar(json[end])) ++end;
      const std::string_view word = json.substr(i, end - i);
      const bool in_beam_list = !containers.empty() && containers.back();
      if (word == "NaN" || word == "Infinity" || word == "-Infinity") {
        out += '"';
        out.append(word);
        out += '"';
      } else if (word == "null" && in_beam_list) {
        out += "\"NaN\"";
      } else {
        out.append(word);
      }
      i = end;
      continue;
    }
    out += c;
    ++i;
  }
  return out;
}

Status JsonToMessage(std::string_view json, google::protobuf::Message* message) {
  Status status = ParseQuoted(QuoteNonFiniteNumbers(json), message);
  if (!status.ok() && status.message().rfind("malformed JSON", 0) == 0) {
    if (const auto word = UnreadableNonFinite(json))
      return Status::InvalidArgument("malformed JSON: '" + word->first + "' (line " +
                                     std::to_string(word->second) +
                                     ") is not a JSON number: use Infinity, -Infinity, NaN or "
                                     "null (in ranges, a no-return)");
  }
  return status;
}

StatusOr<std::string> ReadTextFile(const std::string& path, std::size_t max_bytes) {
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (!fs::exists(status)) return Status::NotFound("no such file");
  if (!fs::is_regular_file(status)) return Status::InvalidArgument("not a regular file");
  const std::uintmax_t size = fs::file_size(path, error);
  if (error) return Status::Internal("cannot read its size: " + error.message());
  if (size > max_bytes)
    return Status::InvalidArgument("file of " + std::to_string(size) +
                                   " bytes, more than the limit of " + std::to_string(max_bytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Internal("cannot open the file for reading");
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size))
    return Status::Internal("read fewer bytes than the file holds");
  return text;
}

Status ReadJsonFile(const std::string& path, google::protobuf::Message* message) {
  StatusOr<std::string> text = ReadTextFile(path, kMaxJsonFileBytes);
  if (!text.ok()) return text.status().WithContext(path);
  return JsonToMessage(*text, message).WithContext(path);
}

std::string MessageToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  std::string json;
  // Printing a well-formed message cannot fail: every field palletdock uses
  // has a JSON form (non-finite doubles become "NaN"/"Infinity").
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, options);
  assert(status.ok());
  (void)status;
  return json;
}

}  // namespace palletdock
