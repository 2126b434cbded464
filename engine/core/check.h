// Precondition checks. A broken precondition is a bug in the caller: it throws
// saccade::CheckError naming file:line, the condition and the offending values.
// Expected bad outcomes (corrupt files, no pattern found) use Status instead.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace saccade {

class CheckError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] void ThrowCheck(const char* file, int line, const char* cond, const std::string& msg);
}  // namespace detail

}  // namespace saccade

#define SACCADE_CHECK(cond)                                                            \
  do {                                                                                 \
    if (!(cond)) ::saccade::detail::ThrowCheck(__FILE__, __LINE__, #cond, std::string()); \
  } while (0)

// SACCADE_CHECK_MSG(i < n, "i=" << i << " n=" << n)
#define SACCADE_CHECK_MSG(cond, stream_expr)                                   \
  do {                                                                         \
    if (!(cond)) {                                                             \
      std::ostringstream saccade_check_os_;                                    \
      saccade_check_os_ << stream_expr;                                        \
      ::saccade::detail::ThrowCheck(__FILE__, __LINE__, #cond, saccade_check_os_.str()); \
    }                                                                          \
  } while (0)
