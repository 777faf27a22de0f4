// Thread names, so that top -H, ps -L, /proc/PID/task/*/comm and a debugger show which of a
// process's threads is which.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace bytewrist::rt {

// The kernel keeps at most 15 characters of a thread's name; a longer one is cut to them.
inline constexpr std::size_t kMaxThreadName = 15;

// Names the calling thread (best effort: a refusal leaves the name it had).
void name_this_thread(std::string_view name) noexcept;
// The calling thread's name ("" when it cannot be read).
std::string this_threads_name();

}  // namespace bytewrist::rt
