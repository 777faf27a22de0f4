// A value or a typed error. std::expected is C++23; this is the small subset the project needs.
// [[nodiscard]]: a dropped Expected or Status does not compile; where dropping is right, the call
// site says so with (void) and why. The project's one error style: an error is a struct FooError
//  - with an enum class saying what went wrong, the thing callers branch on (`code` of FooErrc; the
//    codec and ipc types name it `kind`);
//  - with the context that locates it (motor, leg, axis, key, errno, the offending value), as
//    fields; text that is itself data (the daemon's refusal, a config rule's finding) is one too;
//  - with message(), the text for people, built from code and context at the edge (CLI, log,
//    reply), never on the real-time path.
// An error that needs no context is the enum class itself with a to_string() (can::SendError).
// Never a bare std::string or a struct holding only a message: callers could not tell errors apart.
#pragma once

#include <utility>
#include <variant>

namespace bytewrist {

template <class E>
struct Unexpected {
  E error;
};

template <class E>
Unexpected<E> unexpected(E error) {
  return Unexpected<E>{std::move(error)};
}

template <class T, class E>
class [[nodiscard]] Expected {
 public:
  Expected(T value) : storage_(std::in_place_index<0>, std::move(value)) {}
  Expected(Unexpected<E> error) : storage_(std::in_place_index<1>, std::move(error.error)) {}

  bool has_value() const { return storage_.index() == 0; }
  explicit operator bool() const { return has_value(); }

  T& value() & { return std::get<0>(storage_); }
  const T& value() const& { return std::get<0>(storage_); }
  T&& value() && { return std::get<0>(std::move(storage_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }

  const E& error() const { return std::get<1>(storage_); }

 private:
  std::variant<T, E> storage_;
};

// Success without a value.
struct Ok {};
template <class E>
using Status = Expected<Ok, E>;

}  // namespace bytewrist
