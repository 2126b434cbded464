// Status and Result<T>: the engine's way to report an expected bad outcome
// (corrupt file, too few events, solver did not converge) with a message a
// user can act on. The CLI maps the code to its exit status; the GUI shows it.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

#include "engine/core/check.h"

namespace saccade {

enum class StatusCode {
  kOk = 0,
  kFailure,          // the operation ran and did not succeed (no convergence, nothing found)
  kBadInput,         // the user's data is malformed, truncated or inconsistent
  kInvalidArgument,  // an option or argument is out of range
  kNotFound,         // a file, stream or dataset does not exist
  kIoError,          // the operating system refused (permissions, disk full)
  kUnsupported,      // a valid input that this build cannot handle (missing codec)
  kCancelled,        // the user asked to stop
  kConflict,         // a file changed on disk since it was read (someone else saved it)
};

const char* StatusCodeName(StatusCode code);

// Exit code of the CLI convention: 0 ok, 1 failure, 2 usage, 3 bad input.
int ExitCodeFor(StatusCode code);

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status Failure(std::string m) { return {StatusCode::kFailure, std::move(m)}; }
  static Status BadInput(std::string m) { return {StatusCode::kBadInput, std::move(m)}; }
  static Status InvalidArgument(std::string m) { return {StatusCode::kInvalidArgument, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status Unsupported(std::string m) { return {StatusCode::kUnsupported, std::move(m)}; }
  static Status Cancelled(std::string m = "cancelled") { return {StatusCode::kCancelled, std::move(m)}; }
  static Status Conflict(std::string m) { return {StatusCode::kConflict, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }
  // "bad input: <message>"
  std::string ToString() const;
  // Returns a copy whose message is "<context>: <message>".
  // "context: message"; a message that already begins with "context: " is kept as it is.
  Status WithContext(const std::string& context) const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// Either a value or a non-ok Status. Accessing the value of a failed Result is a bug.
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit on purpose
  Result(Status status) : status_(std::move(status)) {  // NOLINT
    SACCADE_CHECK_MSG(!status_.ok(), "a Result built from a Status must carry an error");
  }

  bool ok() const { return value_.has_value(); }
  const Status& status() const { return status_; }

  T& value() & {
    SACCADE_CHECK_MSG(ok(), "value() of a failed Result: " << status_.ToString());
    return *value_;
  }
  const T& value() const& {
    SACCADE_CHECK_MSG(ok(), "value() of a failed Result: " << status_.ToString());
    return *value_;
  }
  T&& value() && {
    SACCADE_CHECK_MSG(ok(), "value() of a failed Result: " << status_.ToString());
    return std::move(*value_);
  }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

 private:
  std::optional<T> value_;
  Status status_;
};

}  // namespace saccade

// Propagate a non-ok Status from the current function.
#define SACCADE_RETURN_IF_ERROR(expr)          \
  do {                                         \
    ::saccade::Status saccade_st_ = (expr);    \
    if (!saccade_st_.ok()) return saccade_st_; \
  } while (0)
