#pragma once

#include <cstddef>
#include <memory>
#include <new>
#include <type_traits>

#include <Eigen/Core>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#if defined(__SANITIZE_ADDRESS__)
#define SCETO_ARENA_POISONS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define SCETO_ARENA_POISONS 1
#endif
#endif
#if defined(SCETO_ARENA_POISONS)
#include <sanitizer/asan_interface.h>
#endif

namespace sceto::detail {

// One allocation for the many work buffers of a solve, handed out as Eigen maps. A solver's
// first solve touches each page of its buffers for the first time, and a page fault is dear on
// some machines: on a virtual machine, several microseconds per 4 KiB page, 12 to 14 % of a
// fresh solve of the four-drone plan (9.6 MB of buffers) in separate Eigen allocations. On
// Linux an arena of 256 KiB or more is aligned to 2 MiB, rounded up to whole 2 MiB and advised
// to be backed by transparent huge pages, where the kernel allows them: one fault per 2 MiB.
// The buffers are laid out by running the same binding function twice (build()): once to
// count, once to hand out storage.
class BufferArena {
 public:
  BufferArena() = default;
  BufferArena(const BufferArena&) = delete;
  BufferArena& operator=(const BufferArena&) = delete;

  // Calls bind(*this) to count what it takes, allocates that, and calls it again to hand it
  // out; bind must take the same sizes in the same order both times. Maps bound in the first
  // call point nowhere and must not be read.
  template <class Bind>
  void build(Bind&& bind) {
    storage_.reset();
    counting_ = true;
    used_ = 0;
    bind(*this);
    allocate(used_);
    counting_ = false;
    used_ = 0;
    bind(*this);
  }

  // Storage for count values of type T, aligned to a cache line.
  template <class T>
  T* take(Eigen::Index count) {
    static_assert(std::is_trivially_copyable_v<T> && alignof(T) <= line, "arena buffers hold plain numbers");
    const std::size_t offset = round_up(used_, line);
    const std::size_t bytes = sizeof(T) * static_cast<std::size_t>(count > 0 ? count : 0);
    used_ = bytes > 0 ? offset + bytes + red_zone : used_;
    if (counting_ || !storage_) return nullptr;
#if defined(SCETO_ARENA_POISONS)
    ASAN_UNPOISON_MEMORY_REGION(storage_.get() + offset, bytes);
#endif
    return reinterpret_cast<T*>(storage_.get() + offset);
  }

  // Points map, an Eigen::Map of a plain matrix or vector type, at rows x cols (or size)
  // values taken from the arena; placement new is how Eigen rebinds a map.
  template <class Map>
  void bind(Map& map, Eigen::Index rows, Eigen::Index cols) {
    map.~Map();
    new (&map) Map(take<typename Map::Scalar>(rows * cols), rows, cols);
  }

  template <class Map>
  void bind(Map& map, Eigen::Index size) {
    map.~Map();
    new (&map) Map(take<typename Map::Scalar>(size), size);
  }

  std::size_t bytes() const { return capacity_; }

 private:
  static constexpr std::size_t line = 64;
  static constexpr std::size_t huge_page = std::size_t{1} << 21;
  static constexpr std::size_t huge_threshold = std::size_t{1} << 18;
#if defined(SCETO_ARENA_POISONS)
  // Poisoned between buffers, so that the address sanitizer still sees a run past one's end.
  static constexpr std::size_t red_zone = line;
#else
  static constexpr std::size_t red_zone = 0;
#endif

  static std::size_t round_up(std::size_t value, std::size_t unit) { return (value + unit - 1) / unit * unit; }

  struct Release {
    std::size_t alignment;
    std::size_t bytes;
    void operator()(std::byte* p) const {
#if defined(SCETO_ARENA_POISONS)
      ASAN_UNPOISON_MEMORY_REGION(p, bytes);
#endif
      ::operator delete(p, std::align_val_t{alignment});
    }
  };

  void allocate(std::size_t bytes) {
    capacity_ = 0;
    if (bytes == 0) return;
    std::size_t alignment = line;
#if defined(__linux__)
    if (bytes >= huge_threshold) {
      alignment = huge_page;
      bytes = round_up(bytes, huge_page);
    }
#endif
    storage_ = std::unique_ptr<std::byte, Release>(static_cast<std::byte*>(::operator new(bytes, std::align_val_t{alignment})),
                                                   Release{alignment, bytes});
    capacity_ = bytes;
#if defined(__linux__)
    // Advice only: where the kernel refuses it, the pages are ordinary ones.
    if (alignment == huge_page) madvise(storage_.get(), bytes, MADV_HUGEPAGE);
#endif
#if defined(SCETO_ARENA_POISONS)
    ASAN_POISON_MEMORY_REGION(storage_.get(), bytes);
#endif
  }

  std::unique_ptr<std::byte, Release> storage_{nullptr, Release{line, 0}};
  std::size_t capacity_ = 0;
  std::size_t used_ = 0;
  bool counting_ = false;
};

}  // namespace sceto::detail

#undef SCETO_ARENA_POISONS
