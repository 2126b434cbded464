#include "engine/core/status.h"

#include <sstream>

namespace saccade {

namespace detail {
void ThrowCheck(const char* file, int line, const char* cond, const std::string& msg) {
  std::ostringstream os;
  os << file << ":" << line << ": check failed: " << cond;
  if (!msg.empty()) os << " (" << msg << ")";
  throw CheckError(os.str());
}
}  // namespace detail

const char* StatusCodeName(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kFailure: return "failure";
    case StatusCode::kBadInput: return "bad input";
    case StatusCode::kInvalidArgument: return "invalid argument";
    case StatusCode::kNotFound: return "not found";
    case StatusCode::kIoError: return "i/o error";
    case StatusCode::kUnsupported: return "unsupported";
    case StatusCode::kCancelled: return "cancelled";
    case StatusCode::kConflict: return "conflict";
  }
  return "unknown";
}

int ExitCodeFor(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return 0;
    case StatusCode::kInvalidArgument: return 2;
    case StatusCode::kBadInput:
    case StatusCode::kNotFound:
    case StatusCode::kUnsupported: return 3;
    case StatusCode::kFailure:
    case StatusCode::kIoError:
    case StatusCode::kCancelled:
    case StatusCode::kConflict: return 1;
  }
  return 1;
}

std::string Status::ToString() const {
  if (ok()) return "ok";
  return std::string(StatusCodeName(code_)) + ": " + message_;
}

Status Status::WithContext(const std::string& context) const {
  if (ok()) return *this;
  // A message that already starts with this context (a reader named its file, and
  // the caller names it again) keeps one copy.
  if (message_.size() > context.size() && message_.compare(0, context.size(), context) == 0 &&
      message_.compare(context.size(), 2, ": ") == 0)
    return *this;
  return Status(code_, context + ": " + message_);
}

}  // namespace saccade
