#ifndef PALLETDOCK_CORE_COMMON_STATUS_H_
#define PALLETDOCK_CORE_COMMON_STATUS_H_

#include <cassert>
#include <optional>
#include <string>
#include <utility>

namespace palletdock {

// Why an operation did not succeed. Bad input is expected and reported through
// a Status; the server edge maps the codes to gRPC status codes.
enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // the caller's input is wrong; the message names the field
  kNotFound,         // a named thing (model, file) does not exist
  kFailedPrecondition,
  kInternal,
  kCancelled,  // the caller gave up (cancelled, or its deadline passed) mid-way
};

// [[nodiscard]]: a Status that nobody looks at is an error silently lost, so
// the compiler (warnings are errors) refuses to let one be dropped; a caller
// that truly does not care says so with a (void) cast and a comment.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidArgument(std::string message) {
    return Status(StatusCode::kInvalidArgument, std::move(message));
  }
  static Status NotFound(std::string message) {
    return Status(StatusCode::kNotFound, std::move(message));
  }
  static Status FailedPrecondition(std::string message) {
    return Status(StatusCode::kFailedPrecondition, std::move(message));
  }
  static Status Internal(std::string message) {
    return Status(StatusCode::kInternal, std::move(message));
  }
  static Status Cancelled(std::string message) {
    return Status(StatusCode::kCancelled, std::move(message));
  }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // Returns a copy whose message is prefixed with `context` ("scans[2]: ...").
  Status WithContext(const std::string& context) const;
  // The same status with `prefix` written before the message as it is, for
  // field paths: Status("pose.x: not finite").WithPrefix("start.") is
  // "start.pose.x: not finite", where WithContext would write "start: pose...".
  Status WithPrefix(const std::string& prefix) const;

  // "INVALID_ARGUMENT: message", for logs and people.
  std::string ToString() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

const char* StatusCodeName(StatusCode code);

// A value or the reason there is none.
template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(const Status& status) : status_(status) { assert(!status_.ok()); }  // NOLINT
  StatusOr(T value) : value_(std::move(value)) {}                              // NOLINT

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  const T& value() const& {
    assert(ok());
    return *value_;
  }
  T& value() & {
    assert(ok());
    return *value_;
  }
  T&& value() && {
    assert(ok());
    return std::move(*value_);
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

 private:
  Status status_;
  std::optional<T> value_;
};

}  // namespace palletdock

// Returns the status of `expr` from the enclosing function (returning Status
// or StatusOr<T>) when it is not ok:
//   PALLETDOCK_RETURN_IF_ERROR(ValidateScan(scan));
// instead of `if (Status s = ValidateScan(scan); !s.ok()) return s;`.
#define PALLETDOCK_RETURN_IF_ERROR(expr)                                            \
  do {                                                                              \
    if (::palletdock::Status palletdock_status_ = (expr); !palletdock_status_.ok()) \
      return palletdock_status_;                                                    \
  } while (false)

#endif  // PALLETDOCK_CORE_COMMON_STATUS_H_
