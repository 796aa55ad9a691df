#include <sceto/detail/buffer_arena.hpp>

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

namespace {

using sceto::detail::BufferArena;

std::uintptr_t address(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }

}  // namespace

TEST_CASE("an arena hands out aligned buffers of the requested sizes that do not overlap") {
  BufferArena arena;
  Eigen::Map<Eigen::VectorXd> a(nullptr, 0), b(nullptr, 0), empty(nullptr, 0);
  Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic>> columns(nullptr, 3, 0);
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> rows(nullptr, 0, 0);
  Eigen::Map<Eigen::Matrix<Eigen::Index, Eigen::Dynamic, 1>> indices(nullptr, 0);
  int calls = 0;
  arena.build([&](BufferArena& from) {
    ++calls;
    from.bind(a, 7);
    from.bind(empty, 0);
    from.bind(columns, 3, 11);
    from.bind(b, 1);
    from.bind(rows, 5, 4);
    from.bind(indices, 9);
  });
  CHECK(calls == 2);
  CHECK(a.size() == 7);
  CHECK(b.size() == 1);
  CHECK(empty.size() == 0);
  CHECK(columns.rows() == 3);
  CHECK(columns.cols() == 11);
  CHECK(rows.rows() == 5);
  CHECK(rows.cols() == 4);
  CHECK(indices.size() == 9);

  struct Span {
    std::uintptr_t begin, end;
  };
  std::vector<Span> spans = {{address(a.data()), address(a.data() + a.size())},
                             {address(columns.data()), address(columns.data() + columns.size())},
                             {address(b.data()), address(b.data() + b.size())},
                             {address(rows.data()), address(rows.data() + rows.size())},
                             {address(indices.data()), address(indices.data() + indices.size())}};
  for (const Span& span : spans) {
    CHECK(span.begin != 0);
    CHECK(span.begin % 64 == 0);
  }
  std::sort(spans.begin(), spans.end(), [](const Span& x, const Span& y) { return x.begin < y.begin; });
  for (std::size_t i = 1; i < spans.size(); ++i) CHECK(spans[i - 1].end <= spans[i].begin);
  const std::uintptr_t first = spans.front().begin;
  CHECK(spans.back().end - first <= arena.bytes());

  // Every buffer holds its own values.
  a.setConstant(1.0);
  columns.setConstant(2.0);
  b.setConstant(3.0);
  rows.setConstant(4.0);
  indices.setConstant(5);
  CHECK((a.array() == 1.0).all());
  CHECK((columns.array() == 2.0).all());
  CHECK(b[0] == 3.0);
  CHECK((rows.array() == 4.0).all());
  CHECK((indices.array() == 5).all());
}

TEST_CASE("an arena with nothing to hold allocates nothing") {
  BufferArena arena;
  Eigen::Map<Eigen::VectorXd> none(nullptr, 0);
  arena.build([&](BufferArena& from) { from.bind(none, 0); });
  CHECK(none.size() == 0);
  CHECK(arena.bytes() == 0u);
}

TEST_CASE("an arena built again replaces its storage") {
  BufferArena arena;
  Eigen::Map<Eigen::VectorXd> v(nullptr, 0);
  arena.build([&](BufferArena& from) { from.bind(v, 4); });
  v.setConstant(1.0);
  arena.build([&](BufferArena& from) { from.bind(v, 1000); });
  CHECK(v.size() == 1000);
  v.setLinSpaced(0.0, 999.0);
  CHECK(v[999] == 999.0);
  CHECK(arena.bytes() >= 1000 * sizeof(double));
}

#if defined(__linux__)
TEST_CASE("a large arena is one run of whole huge pages") {
  // 256 KiB and more: aligned to 2 MiB and rounded up to a multiple of it, so that the kernel
  // may back it by transparent huge pages.
  BufferArena arena;
  Eigen::Map<Eigen::VectorXd> big(nullptr, 0), small(nullptr, 0);
  arena.build([&](BufferArena& from) {
    from.bind(small, 3);
    from.bind(big, 300 * 1024);
  });
  const std::size_t huge_page = std::size_t{1} << 21;
  CHECK(arena.bytes() % huge_page == 0);
  CHECK(arena.bytes() >= (300 * 1024 + 3) * sizeof(double));
  CHECK(address(small.data()) % huge_page == 0);
  big.setOnes();
  CHECK(big.sum() == 300.0 * 1024);

  BufferArena modest;
  Eigen::Map<Eigen::VectorXd> few(nullptr, 0);
  modest.build([&](BufferArena& from) { from.bind(few, 100); });
  CHECK(modest.bytes() < huge_page);
}
#endif
