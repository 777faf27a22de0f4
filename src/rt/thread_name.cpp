#include "bytewrist/rt/thread_name.hpp"

#include <pthread.h>

#include <array>

namespace bytewrist::rt {

void name_this_thread(std::string_view name) noexcept {
  std::array<char, kMaxThreadName + 1> cut{};
  name.copy(cut.data(), kMaxThreadName);
  pthread_setname_np(pthread_self(), cut.data());
}

std::string this_threads_name() {
  std::array<char, kMaxThreadName + 1> name{};
  if (pthread_getname_np(pthread_self(), name.data(), name.size()) != 0) return {};
  return name.data();
}

}  // namespace bytewrist::rt
