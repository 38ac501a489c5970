// Errors that carry their reason, and results that are either a value or such an error.
//
// Every runtime and cooker entry point that can fail on input returns Result<T>: nothing in
// Coddyac throws on bad data. A failed Result names the problem in words meant for a log
// ("geometry chunk 3: 12 bytes left, 4096 needed for the basis"), plus a code for programs.
#pragma once

#include <cassert>
#include <string>
#include <utility>
#include <variant>

namespace coddyac {

enum class ErrorCode {
  invalid_argument,  // the caller passed something that breaks the documented contract
  io,                // a file could not be opened, read, mapped or written
  truncated,         // the data ends before what it declares
  corrupt,           // the data is inconsistent: bad magic, checksum, count or symbol
  unsupported,       // a valid but unsupported feature (version, glTF extension, ...)
  limit_exceeded,    // a count beyond what Coddyac accepts (protects against hostile files)
  out_of_memory,     // an allocation failed (host or device)
  vulkan,            // a Vulkan call failed
  internal,          // a bug in Coddyac: please report it
};

// A short, stable name for an error code ("corrupt", "truncated", ...).
const char* to_string(ErrorCode code);

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;

  // "corrupt: topology chunk checksum mismatch"
  std::string describe() const { return std::string(to_string(code)) + ": " + message; }
};

inline Error make_error(ErrorCode code, std::string message) { return Error{code, std::move(message)}; }

// Result<T>: a T or an Error. Check ok() (or the bool conversion) before value().
template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : storage_(std::in_place_index<0>, std::move(value)) {}
  Result(Error error) : storage_(std::in_place_index<1>, std::move(error)) {}

  bool ok() const { return storage_.index() == 0; }
  explicit operator bool() const { return ok(); }

  T& value() & { assert(ok()); return std::get<0>(storage_); }
  const T& value() const& { assert(ok()); return std::get<0>(storage_); }
  T&& value() && { assert(ok()); return std::get<0>(std::move(storage_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const { assert(!ok()); return std::get<1>(storage_); }

 private:
  std::variant<T, Error> storage_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)), failed_(true) {}

  bool ok() const { return !failed_; }
  explicit operator bool() const { return ok(); }
  const Error& error() const { assert(failed_); return error_; }

 private:
  Error error_;
  bool failed_ = false;
};

inline const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::invalid_argument: return "invalid argument";
    case ErrorCode::io: return "i/o error";
    case ErrorCode::truncated: return "truncated";
    case ErrorCode::corrupt: return "corrupt";
    case ErrorCode::unsupported: return "unsupported";
    case ErrorCode::limit_exceeded: return "limit exceeded";
    case ErrorCode::out_of_memory: return "out of memory";
    case ErrorCode::vulkan: return "vulkan error";
    case ErrorCode::internal: return "internal error";
  }
  return "unknown error";
}

}  // namespace coddyac

// CODDYAC_TRY(expr): returns the error of a failed Result<void>-like expression from the caller.
#define CODDYAC_TRY(expr)                         \
  do {                                            \
    auto&& _coddyac_result = (expr);              \
    if (!_coddyac_result.ok()) return _coddyac_result.error(); \
  } while (0)
