// expected.h - how every fallible function in veinlight reports failure.
//
// veinlight does not let exceptions cross thread or C boundaries. Functions that can fail on
// bad input or a failing device return Expected<T> (a value or an Error); the error message is
// one line that names what and where ("gray/left_col_03_pos.png: size 640x480, expected
// 1280x1024"). ErrorKind separates bad input (exit status 2) from failures (exit status 1).
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

namespace vl {

enum class ErrorKind {
    BadInput, // the caller's data or request is wrong: a file, an option, a config value
    Failed,   // the input was fine but the work could not be done (device, numerics, I/O)
};

struct Error {
    ErrorKind kind = ErrorKind::Failed;
    std::string message;

    static Error badInput(std::string message) { return {ErrorKind::BadInput, std::move(message)}; }
    static Error failed(std::string message) { return {ErrorKind::Failed, std::move(message)}; }

    // Prefixes the message with where it happened: "calib.yaml: " + message.
    [[nodiscard]] Error in(std::string_view where) const {
        return {kind, std::string(where) + ": " + message};
    }
    // Process exit status for this error: 2 for bad input, 1 otherwise.
    [[nodiscard]] int exitStatus() const { return kind == ErrorKind::BadInput ? 2 : 1; }
};

template <class T>
class [[nodiscard]] Expected {
public:
    Expected(T value)
        : v_(std::move(value)) {} // NOLINT(google-explicit-constructor)
    Expected(Error error)
        : v_(std::move(error)) {} // NOLINT(google-explicit-constructor)

    [[nodiscard]] bool ok() const { return v_.index() == 0; }
    explicit operator bool() const { return ok(); }

    T& value() & { return std::get<0>(v_); }
    const T& value() const& { return std::get<0>(v_); }
    T&& value() && { return std::get<0>(std::move(v_)); }
    T* operator->() { return &value(); }
    const T* operator->() const { return &value(); }
    T& operator*() & { return value(); }
    const T& operator*() const& { return value(); }

    const Error& error() const { return std::get<1>(v_); }

private:
    std::variant<T, Error> v_;
};

template <>
class [[nodiscard]] Expected<void> {
public:
    Expected() = default;
    Expected(Error error)
        : error_(std::move(error))
        , ok_(false) {} // NOLINT

    [[nodiscard]] bool ok() const { return ok_; }
    explicit operator bool() const { return ok_; }
    const Error& error() const { return error_; }

private:
    Error error_;
    bool ok_ = true;
};

using Status = Expected<void>;

} // namespace vl
