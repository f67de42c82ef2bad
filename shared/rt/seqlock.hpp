// A sequence lock for one writer and any number of readers of a trivially copyable value.
// The writer never waits (wait-free, suitable for the RT thread publishing its state); readers
// retry while a write is in progress (lock-free). The payload is stored as atomic words, so
// concurrent reads of a half-written value are not data races; the sequence number tells the
// reader to discard such a copy.
//
// Ordering without fences (ThreadSanitizer does not model std::atomic_thread_fence, and GCC
// refuses it under -fsanitize=thread): each payload word is stored with release and loaded with
// acquire. A reader that sees any word of a newer write therefore also sees that write's odd
// sequence number on its second load, and retries. On x86 these are plain moves; on aarch64 they
// are stlr/ldar, a few extra cycles for a status struct written once per tick.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "shared/rt/spsc_ring.hpp"

namespace coverbal::rt {

template <typename T>
class SeqLock {
  static_assert(std::is_trivially_copyable_v<T>, "values cross threads by copy");
  static constexpr std::size_t kWords =
      (sizeof(T) + sizeof(std::uint64_t) - 1) / sizeof(std::uint64_t);

 public:
  SeqLock() { store(T{}); }
  explicit SeqLock(const T& initial) { store(initial); }
  SeqLock(const SeqLock&) = delete;
  SeqLock& operator=(const SeqLock&) = delete;

  // Writer thread only.
  void write(const T& v) {
    const std::uint64_t s = seq_.load(std::memory_order_relaxed);
    seq_.store(s + 1, std::memory_order_relaxed);  // odd: write in progress
    store(v);  // release stores: ordered after the odd sequence number
    seq_.store(s + 2, std::memory_order_release);
  }

  // Any thread. Retries while the writer is mid-write; returns the sequence (even, grows by 2
  // per write) of the value copied.
  std::uint64_t read(T& out) const {
    std::array<std::uint64_t, kWords> buf;
    for (;;) {
      const std::uint64_t s0 = seq_.load(std::memory_order_acquire);
      if (s0 & 1) continue;
      for (std::size_t i = 0; i < kWords; ++i) buf[i] = words_[i].load(std::memory_order_acquire);
      if (seq_.load(std::memory_order_relaxed) == s0) {
        std::memcpy(static_cast<void*>(&out), buf.data(), sizeof(T));
        return s0;
      }
    }
  }

  T read() const {
    T v;
    read(v);
    return v;
  }

 private:
  void store(const T& v) {
    std::array<std::uint64_t, kWords> buf{};
    std::memcpy(buf.data(), &v, sizeof(T));
    for (std::size_t i = 0; i < kWords; ++i) words_[i].store(buf[i], std::memory_order_release);
  }

  alignas(kCacheLine) std::atomic<std::uint64_t> seq_{0};
  std::array<std::atomic<std::uint64_t>, kWords> words_{};
};

}  // namespace coverbal::rt
