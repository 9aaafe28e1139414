// Errors are values with provenance: a code, a message that says what to do next, and the source
// (a manifest id, a file, a plugin name). Nothing in the SDK throws across the plugin boundary.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <variant>

namespace seamtrack {

enum class ErrorCode {
  invalid_argument,  // bad input: manifest, parameter, file, packet
  invalid_state,     // the call is not allowed in the current lifecycle state
  not_found,         // a plugin, file, capability or item that does not exist
  incompatible,      // version, ABI or kind mismatch
  unavailable,       // a device or peer that does not answer
  timeout,
  io,
  plugin_failure,  // a plugin threw, returned null or broke its contract
  internal,        // our own bug
};

std::string_view to_string(ErrorCode code) noexcept;

struct Error {
  ErrorCode code = ErrorCode::internal;
  std::string message;
  std::string source;  // who reports it: manifest id, file path or component name; may be empty

  // "source: message", or the message alone without a source.
  [[nodiscard]] std::string what() const;
  // Returns a copy with `source` set when it was empty, for passing errors up a layer.
  [[nodiscard]] Error with_source(std::string_view new_source) const&;
};

// Result<T> holds a T or an Error (std::expected arrives with C++23).
template <class T>
class [[nodiscard]] Result {
 public:
  static_assert(!std::is_same_v<T, Error>, "Result<Error> is ambiguous");
  Result(T value) : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit on purpose
  Result(Error error) : v_(std::in_place_index<1>, std::move(error)) {}  // NOLINT

  [[nodiscard]] bool ok() const noexcept { return v_.index() == 0; }
  explicit operator bool() const noexcept { return ok(); }

  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }

  const Error& error() const& { return std::get<1>(v_); }
  Error&& error() && { return std::get<1>(std::move(v_)); }

 private:
  std::variant<T, Error> v_;
};

// Status: success, or an Error.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(Error error) : error_(std::move(error)) {}  // NOLINT: implicit on purpose

  [[nodiscard]] bool ok() const noexcept { return !error_.has_value(); }
  explicit operator bool() const noexcept { return ok(); }
  const Error& error() const& { return *error_; }
  Error&& error() && { return std::move(*error_); }

 private:
  std::optional<Error> error_;
};

// The first failure among several Results and Statuses, or ok: for reading many parameters.
//   if (Status s = first_error(speed, rate, seed); !s) return s;
template <class... Outcomes>
Status first_error(const Outcomes&... outcomes) {
  Status first;
  ((first.ok() && !outcomes.ok() ? (first = Status(outcomes.error()), true) : false), ...);
  return first;
}

inline Error make_error(ErrorCode code, std::string message, std::string source = {}) {
  return Error{code, std::move(message), std::move(source)};
}

}  // namespace seamtrack
