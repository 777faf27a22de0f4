// A single-writer, many-reader seqlock: the newest value of a small trivially copyable struct,
// handed between threads without a lock the reader can block on. The reader never waits: try_load()
// fails while a write is in progress and the caller keeps its previous copy. The payload is stored
// as relaxed atomic words, so concurrent reads and writes are race-free in the C++ memory model.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace bytewrist::loop {

template <class T>
class Seqlock {
  static_assert(std::is_trivially_copyable_v<T>, "a seqlock copies its value bytewise");

 public:
  Seqlock() { store(T{}); }

  // One writer at a time (callers with several writers serialise them among themselves).
  void store(const T& value) {
    std::array<std::uint64_t, kWords> buffer{};
    std::memcpy(buffer.data(), &value, sizeof(T));
    const std::uint64_t sequence = sequence_.load(std::memory_order_relaxed);
    sequence_.store(sequence + 1, std::memory_order_relaxed);  // odd: write in progress
    // Release stores of the words (not a fence: ThreadSanitizer does not model fences) keep the
    // odd sequence ahead of every word.
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buffer[i], std::memory_order_release);
    sequence_.store(sequence + 2, std::memory_order_release);
  }

  // Copies a consistent value into `out`; false (out untouched) if a write overlapped the read.
  bool try_load(T& out) const {
    const std::uint64_t before = sequence_.load(std::memory_order_acquire);
    if (before & 1U) return false;
    std::array<std::uint64_t, kWords> buffer;
    // Acquire loads keep the second sequence read behind every word (a word from a newer store
    // makes it see that store's odd or later sequence).
    for (std::size_t i = 0; i < kWords; ++i) buffer[i] = words_[i].load(std::memory_order_acquire);
    if (sequence_.load(std::memory_order_relaxed) != before) return false;
    std::memcpy(static_cast<void*>(&out), buffer.data(), sizeof(T));
    return true;
  }

  // For non-real-time readers: retries until a consistent copy is read.
  T load() const {
    T out{};
    while (!try_load(out)) {
    }
    return out;
  }

  // Even, and growing by 2 per store: lets a reader see whether anything new arrived.
  std::uint64_t version() const { return sequence_.load(std::memory_order_acquire); }

 private:
  static constexpr std::size_t kWords =
      (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);
  std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace bytewrist::loop
