#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace palpate {

// A caller's mistake or bad input (empty cloud, wrong units, bad file, non-finite pose). The message
// names the input, the value at fault and the remedy, so it can be shown to a user as it is.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

// Not an error of the input: something the command needs is not there yet (an external runner's
// probe files, docs/external_runner.md). Nothing is recorded as a fault; the CLI exits with
// kExitTryAgainLater and the command can simply be run again later.
class TryAgainLater : public Error {
 public:
  explicit TryAgainLater(const std::string& message) : Error(message) {}
};
// sysexits.h's EX_TEMPFAIL: "temporary failure, try again later" (README "Exit codes").
inline constexpr int kExitTryAgainLater = 75;

// A broken internal invariant: a bug in Palpate, never the user's fault.
class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& message) : std::logic_error(message) {}
};

namespace detail {
[[noreturn]] void failCheck(const char* condition, const char* file, int line,
                            const std::string& message);
}  // namespace detail

}  // namespace palpate

// Always-on invariant check (also in Release builds); throws palpate::InternalError.
#define PALPATE_CHECK(condition, message)                                         \
  do {                                                                            \
    if (!(condition)) {                                                           \
      std::ostringstream palpate_check_os_;                                       \
      palpate_check_os_ << message;                                               \
      ::palpate::detail::failCheck(#condition, __FILE__, __LINE__,                \
                                   palpate_check_os_.str());                      \
    }                                                                             \
  } while (false)
