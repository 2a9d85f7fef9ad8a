/// Unit tests of the fixed-capacity containers of the activation layer (ring buffer, priority
/// queue, SPSC queue) and of the torn-read-safe 64-bit clock, single-threaded (the races run
/// in activation_race.cpp on the host). Random operation sequences are checked against
/// simple reference models; seeds come from rng_for.

#include <lieact/activation/clock64.hpp>
#include <lieact/activation/feature.hpp>
#include <lieact/activation/priority_queue.hpp>
#include <lieact/activation/ring_buffer.hpp>
#include <lieact/activation/spsc_queue.hpp>
#include <lieact_test/helpers.hpp>
#include <lieact_test/test.hpp>

#include <cstdint>

using namespace lieact;
using lieact::test::Rng;
using lieact::test::rng_for;

namespace {

using lieact::test::cases;

/// Reference deque: a plain array shifted on pop.
template <std::size_t N>
struct ModelDeque {
  int v[N] = {};
  std::size_t n = 0;
  void push_overwrite(int x) {
    if (n == N) {
      for (std::size_t i = 1; i < N; ++i) v[i - 1] = v[i];
      v[N - 1] = x;
    } else {
      v[n++] = x;
    }
  }
  int pop_front() {
    const int x = v[0];
    for (std::size_t i = 1; i < n; ++i) v[i - 1] = v[i];
    --n;
    return x;
  }
};

struct Item {
  int key = 0;
  int id = 0;
};
struct ByKey {
  bool operator()(const Item& a, const Item& b) const noexcept { return a.key < b.key; }
};

}  // namespace

LIEACT_TEST(ring_buffer_basic) {
  RingBuffer<int, 3> r;
  LIEACT_CHECK(r.empty() && r.capacity() == 3);
  int out = 0;
  LIEACT_CHECK(!r.pop_front(out) && !r.pop_back(out));
  LIEACT_CHECK(!r.push(1) && !r.push(2) && !r.push(3));
  LIEACT_CHECK(r.full());
  LIEACT_CHECK(!r.try_push(4));
  LIEACT_CHECK(r.push(4));  // overwrites 1
  LIEACT_CHECK(r.front() == 2 && r.back() == 4 && r[1] == 3);
  LIEACT_CHECK(r.pop_back(out) && out == 4);
  LIEACT_CHECK(r.pop_front(out) && out == 2);
  LIEACT_CHECK(r.size() == 1 && r.front() == 3);
  r.clear();
  LIEACT_CHECK(r.empty());
  RingBuffer<int, 1> one;
  LIEACT_CHECK(!one.push(7) && one.push(8) && one.front() == 8);
}

LIEACT_TEST(ring_buffer_against_model) {
  Rng rng = rng_for(201);
  RingBuffer<int, 5> r;
  ModelDeque<5> m;
  const int n = cases(20000, 2000);
  bool same = true;
  for (int i = 0; i < n; ++i) {
    const std::uint32_t op = rng.below(3);
    if (op < 2) {
      const bool dropped = r.push(i);
      same = same && (dropped == (m.n == 5));
      m.push_overwrite(i);
    } else {
      int out = -1;
      const bool got = r.pop_front(out);
      same = same && (got == (m.n > 0));
      if (got) same = same && out == m.pop_front();
    }
    same = same && r.size() == m.n;
    for (std::size_t k = 0; k < m.n; ++k) same = same && r[k] == m.v[k];
  }
  LIEACT_CHECK(same);
}

LIEACT_TEST(ring_buffer_of_features) {
  RingBuffer<FeatureSE3<float>, 4> r;
  for (int i = 0; i < 6; ++i) {
    FeatureSE3<float> f;
    f.t = TimeSpan::at(i);
    f.s(0) = static_cast<float>(i);
    (void)r.push(f);
  }
  LIEACT_CHECK(r.size() == 4 && r.front().t.begin == 2 && r.back().s(0) == 5.0f);
}

LIEACT_TEST(priority_queue_order_and_fifo_ties) {
  PriorityQueue<Item, 8, ByKey> q;
  const int keys[] = {3, 1, 3, 2, 5, 3, 1, 5};
  for (int i = 0; i < 8; ++i) LIEACT_CHECK(q.try_push(Item{keys[i], i}));
  LIEACT_CHECK(q.full() && !q.try_push(Item{9, 99}));
  // Expected: by key descending, equal keys in insertion order.
  const int want_id[] = {4, 7, 0, 2, 5, 3, 1, 6};
  Item it;
  for (int i = 0; i < 8; ++i) {
    LIEACT_CHECK(q.pop(it));
    LIEACT_CHECK(it.id == want_id[i]);
  }
  LIEACT_CHECK(!q.pop(it) && q.empty());
}

LIEACT_TEST(priority_queue_push_evict) {
  PriorityQueue<Item, 4, ByKey> q;
  for (int i = 0; i < 4; ++i) LIEACT_CHECK(q.push_evict(Item{i + 1, i}));  // keys 1..4
  LIEACT_CHECK(!q.push_evict(Item{1, 10}));  // not more relevant than the least (1)
  LIEACT_CHECK(q.push_evict(Item{3, 11}));   // evicts key 1
  const int want_key[] = {4, 3, 3, 2};
  const int want_id[] = {3, 2, 11, 1};
  Item it;
  for (int i = 0; i < 4; ++i) {
    LIEACT_CHECK(q.pop(it));
    LIEACT_CHECK(it.key == want_key[i] && it.id == want_id[i]);
  }
  // Among equal least elements the newest is evicted.
  PriorityQueue<Item, 3, ByKey> e;
  LIEACT_CHECK(e.push_evict(Item{1, 0}) && e.push_evict(Item{1, 1}) && e.push_evict(Item{1, 2}));
  LIEACT_CHECK(e.push_evict(Item{2, 3}));
  const int want_e[] = {3, 0, 1};
  for (int i = 0; i < 3; ++i) {
    LIEACT_CHECK(e.pop(it));
    LIEACT_CHECK(it.id == want_e[i]);
  }
  PriorityQueue<int, 1> single;
  LIEACT_CHECK(single.push_evict(5) && !single.push_evict(4) && single.push_evict(6));
  LIEACT_CHECK(single.top() == 6);
}

LIEACT_TEST(priority_queue_against_model) {
  Rng rng = rng_for(202);
  PriorityQueue<Item, 16, ByKey> q;
  Item model[16];
  std::size_t n = 0;
  int next_id = 0;
  bool same = true;
  const int count = cases(20000, 2000);
  for (int i = 0; i < count; ++i) {
    if (rng.below(2) == 0) {
      const Item v{static_cast<int>(rng.below(6)), next_id++};
      const bool ok = q.try_push(v);
      same = same && (ok == (n < 16));
      if (ok) model[n++] = v;
    } else {
      Item out;
      const bool ok = q.pop(out);
      same = same && (ok == (n > 0));
      if (ok) {
        // Model: the largest key, the smallest id among those.
        std::size_t best = 0;
        for (std::size_t k = 1; k < n; ++k)
          if (model[k].key > model[best].key ||
              (model[k].key == model[best].key && model[k].id < model[best].id))
            best = k;
        same = same && out.key == model[best].key && out.id == model[best].id;
        model[best] = model[--n];
      }
    }
    same = same && q.size() == n;
  }
  LIEACT_CHECK(same);
}

LIEACT_TEST(spsc_queue_single_thread) {
  SpscQueue<int, 4> q;
  LIEACT_CHECK(q.empty() && q.capacity() == 4);
  int out = 0;
  LIEACT_CHECK(!q.try_pop(out));
  bool ok = true;
  int next_in = 0;
  int next_out = 0;
  Rng rng = rng_for(203);
  for (int i = 0; i < cases(20000, 2000); ++i) {
    if (rng.below(2) == 0) {
      const bool pushed = q.try_push(next_in);
      ok = ok && (pushed == (next_in - next_out < 4));
      if (pushed) ++next_in;
    } else {
      const bool popped = q.try_pop(out);
      ok = ok && (popped == (next_in > next_out));
      if (popped) ok = ok && out == next_out++;
    }
    ok = ok && q.size() == static_cast<std::size_t>(next_in - next_out);
  }
  LIEACT_CHECK(ok);
}

LIEACT_TEST(clock64_store_load) {
  Clock64 c;
  LIEACT_CHECK(c.load() == 0);
  const TimeNs values[] = {1, 0xFFFFFFFFll, 0x100000000ll, 0x1FFFFFFFFll, kTimeMax,
                           0x123456789ABCDEFll};
  for (TimeNs v : values) {
    c.store(v);
    LIEACT_CHECK(c.load() == v);
    LIEACT_CHECK(c.writer_value() == v);
    TimeNs t = -1;
    LIEACT_CHECK(c.try_load(t, 1) && t == v);
  }
  Clock64 tick(0xFFFFFFFFll - 500);
  tick.advance(1000);  // carries into the high word
  LIEACT_CHECK(tick.load() == 0xFFFFFFFFll + 500);
  TimeNs t = 7;
  LIEACT_CHECK(!tick.try_load(t, 0) && t == 7);
}
