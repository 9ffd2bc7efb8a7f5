// The AVX-512 kernels against their scalar forms: the batched loop's cull (batch_kernel.h,
// cull_slots_wide; the same touching slots, owners and ended contacts, in the same order, on
// random lists) and the neighbour search (pair_search_wide.h; the same lists).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "dem/batch_kernel.h"
#include "dem/neighbor_list.h"
#include "dem/rng.h"
#include "dem/wide.h"

namespace clinker::dem::internal {
namespace {

struct CullOut {
  std::size_t n = 0, n_reset = 0;
  std::vector<uint32_t> slot, owner, reset, reset_owner;
};

// A random list over `particles` spheres in a 4 mm box: 0-19 slots a particle (groups of 8 with
// every tail length), partners anywhere, a quarter of the slots with a periodic image, a third
// holding a contact, and (with `excluded`) a tenth marked excluded. Radii 0.8-1.2 mm, or all
// 1 mm with `uniform`; about a third of the pairs touch.
TEST(BatchKernel, WideCullEqualsTheScalarCull) {
  if (!wide_available(1000)) GTEST_SKIP() << "no AVX-512 on this CPU: the wide cull is unused";
  const char* env = std::getenv("CLINKER_TEST_SEED");
  const uint64_t seed = env ? std::strtoull(env, nullptr, 10) : 12;
  std::printf("seed %llu (CLINKER_TEST_SEED)\n", static_cast<unsigned long long>(seed));
  const std::size_t particles = 1000;
  uint64_t counter = 0;
  auto u = [&](uint64_t stream) { return counter_uniform(seed, 0, stream, counter++); };
  for (const bool uniform : {true, false}) {
    for (const bool with_excluded : {false, true}) {
      std::vector<Vec3> x(particles);
      std::vector<double> radius(particles, 1e-3);
      for (std::size_t i = 0; i < particles; ++i) {
        x[i] = {4e-3 * u(1), 4e-3 * u(1), 4e-3 * u(1)};
        if (!uniform) radius[i] = 1e-3 * (0.8 + 0.4 * u(2));
      }
      std::vector<Vec3> shifts(27);
      for (std::size_t k = 0; k < 27; ++k) {
        if (k != NeighborList::kNoShift) shifts[k] = {2e-3 * (u(3) - 0.5), 2e-3 * (u(3) - 0.5), 0};
      }
      std::vector<uint32_t> offset(particles + 1, 0), neighbor, contact;
      std::vector<uint8_t> image, excluded;
      for (std::size_t i = 0; i < particles; ++i) {
        const std::size_t slots = std::size_t(20 * u(4));
        for (std::size_t k = 0; k < slots; ++k) {
          neighbor.push_back(uint32_t(double(particles) * u(5)));
          image.push_back(u(6) < 0.25 ? uint8_t(27 * u(6)) : NeighborList::kNoShift);
          contact.push_back(u(7) < 1.0 / 3 ? uint32_t(contact.size()) : NeighborList::kNoContact);
          excluded.push_back(u(8) < 0.1 ? 1 : 0);
        }
        offset[i + 1] = uint32_t(neighbor.size());
      }
      const uint8_t* ex = with_excluded ? excluded.data() : nullptr;
      std::size_t touching = 0, ended = 0;
      // Chunks of up to 64 particles, as the pass cuts them; the outputs need 8 entries of room.
      for (std::size_t b = 0; b < particles; b += 64) {
        const std::size_t e = std::min(particles, b + 64);
        const std::size_t room = offset[e] - offset[b] + 8;
        CullOut scalar, wide;
        for (CullOut* o : {&scalar, &wide}) {
          o->slot.assign(room, 0);
          o->owner.assign(room, 0);
          o->reset.assign(room, 0);
          o->reset_owner.assign(room, 0);
        }
        auto run = [&](auto cull, CullOut& o) {
          o.n = cull(x.data(), radius.data(), offset.data(), neighbor.data(), image.data(),
                     contact.data(), ex, shifts.data(), b, e, o.slot.data(), o.owner.data(),
                     o.reset.data(), o.reset_owner.data(), o.n_reset, 2e-3);
        };
        if (uniform) {
          run(cull_slots<true>, scalar);
          run(cull_slots_wide<true>, wide);
        } else {
          run(cull_slots<false>, scalar);
          run(cull_slots_wide<false>, wide);
        }
        ASSERT_EQ(wide.n, scalar.n) << "chunk " << b;
        ASSERT_EQ(wide.n_reset, scalar.n_reset) << "chunk " << b;
        for (std::size_t k = 0; k < scalar.n; ++k) {
          ASSERT_EQ(wide.slot[k], scalar.slot[k]) << "chunk " << b << " pair " << k;
          ASSERT_EQ(wide.owner[k], scalar.owner[k]) << "chunk " << b << " pair " << k;
        }
        for (std::size_t k = 0; k < scalar.n_reset; ++k) {
          ASSERT_EQ(wide.reset[k], scalar.reset[k]) << "chunk " << b << " ended " << k;
          ASSERT_EQ(wide.reset_owner[k], scalar.reset_owner[k]) << "chunk " << b << " ended " << k;
        }
        touching += scalar.n;
        ended += scalar.n_reset;
      }
      // The case is a real one: many pairs touch, many contacts end, many do not.
      EXPECT_GT(touching, neighbor.size() / 5);
      EXPECT_LT(touching, neighbor.size() * 4 / 5);
      EXPECT_GT(ended, neighbor.size() / 20);
    }
  }
}

}  // namespace
}  // namespace clinker::dem::internal

namespace clinker::dem {
namespace {

// The neighbour search's AVX-512 form (pair_search_wide.h) against the scalar walk, through
// NeighborList::build: the same offsets, neighbours and images, on random spheres — uniform and
// polydisperse, in a closed box, periodic in x and y, and with a two-cell periodic axis (where a
// cell is visited twice through opposite shifts), with 1 and 2 threads.
TEST(PairSearch, WideSearchFindsTheScalarSearchsPairs) {
  if (!internal::wide_available(1000)) GTEST_SKIP() << "no AVX-512 on this CPU: it is unused";
  const char* env = std::getenv("CLINKER_TEST_SEED");
  const uint64_t seed = env ? std::strtoull(env, nullptr, 10) : 5;
  std::printf("seed %llu (CLINKER_TEST_SEED)\n", static_cast<unsigned long long>(seed));
  uint64_t counter = 0;
  auto u = [&](uint64_t stream) { return counter_uniform(seed, 1, stream, counter++); };
  struct Box {
    Vec3 hi;
    std::array<bool, 3> periodic;
  };
  const Box boxes[] = {{{12e-3, 12e-3, 12e-3}, {false, false, false}},
                       {{12e-3, 12e-3, 12e-3}, {true, true, false}},
                       {{12e-3, 12e-3, 5.5e-3}, {true, false, true}}};  // z: two cells
  std::size_t pairs_seen = 0, images_seen = 0;
  for (const bool uniform : {true, false}) {
    for (const Box& box : boxes) {
      Particles p;
      for (int k = 0; k < 3000; ++k) {
        ParticleInit init;
        init.position = {box.hi.x * u(1), box.hi.y * u(1), box.hi.z * u(1)};
        init.radius = uniform ? 0.4e-3 : 0.4e-3 * (0.5 + u(2));
        init.density = 3150;
        p.add(init);
      }
      Domain domain;
      domain.hi = box.hi;
      domain.periodic = box.periodic;
      for (int threads : {1, 2}) {
        NeighborList wide, scalar;
        scalar.wide_search = false;
        wide.build(p, domain, 0.2e-3, threads, {}, false);
        scalar.build(p, domain, 0.2e-3, threads, {}, false);
        ASSERT_EQ(wide.offset, scalar.offset) << "uniform " << uniform << ", threads " << threads;
        ASSERT_EQ(wide.neighbor, scalar.neighbor);
        ASSERT_EQ(wide.image, scalar.image);
        pairs_seen += scalar.n_slots();
        for (uint8_t code : scalar.image) images_seen += code != NeighborList::kNoShift;
      }
    }
  }
  EXPECT_GT(pairs_seen, 100000u);
  EXPECT_GT(images_seen, 1000u);
}

// The two-level search (neighbor_list.cc, large_pairs: cells sized by the small particles, the
// large ones' pairs found apart) against the one-level search: the same offsets, neighbours and
// images, for 25 balls of 10 mm among 3000 grains of 1.0-1.35 mm (as the P6 with clinker), in a
// box the balls fill densely and in a sparse one (whose cells are enlarged), with the wide and
// the scalar walk, 1 and 2 threads. A ball placed against the box's corner and one beyond the
// box (the cells clamp) included.
TEST(PairSearch, TwoLevelSearchFindsTheOneLevelSearchsPairs) {
  const char* env = std::getenv("CLINKER_TEST_SEED");
  const uint64_t seed = env ? std::strtoull(env, nullptr, 10) : 7;
  std::printf("seed %llu (CLINKER_TEST_SEED)\n", static_cast<unsigned long long>(seed));
  uint64_t counter = 0;
  auto u = [&](uint64_t stream) { return counter_uniform(seed, 2, stream, counter++); };
  std::size_t pairs_seen = 0, large_pairs_seen = 0;
  for (const double side : {0.04, 0.3}) {
    Particles p;
    for (int k = 0; k < 3025; ++k) {
      ParticleInit init;
      const bool ball = k % 121 == 60;  // 25 balls, spread over the indices
      init.position = {side * u(1), side * u(1), 0.5 * side * u(1)};
      if (k == 60) init.position = {0, 0, 0};
      if (k == 181) init.position = {side + 0.004, 0.5 * side, -0.003};
      init.radius = ball ? 0.01 : 1e-3 * (1.0 + 0.35 * u(2));
      init.density = 3150;
      p.add(init);
    }
    Domain domain;
    domain.hi = {side, side, 0.5 * side};
    for (const bool wide : {true, false}) {
      for (int threads : {1, 2}) {
        NeighborList two, one;
        two.wide_search = one.wide_search = wide;
        one.two_level_search = false;
        two.build(p, domain, 0.2e-3, threads, {}, false);
        one.build(p, domain, 0.2e-3, threads, {}, false);
        EXPECT_GT(two.cells()[0], one.cells()[0]) << "the two-level search was not taken";
        ASSERT_EQ(two.offset, one.offset) << "side " << side << ", wide " << wide;
        ASSERT_EQ(two.neighbor, one.neighbor);
        ASSERT_EQ(two.image, one.image);
        pairs_seen += one.n_slots();
        for (std::size_t i = 0; i < p.size(); ++i) {
          for (uint32_t s = one.offset[i]; s < one.offset[i + 1]; ++s) {
            large_pairs_seen += p.radius[i] > 0.005 || p.radius[one.neighbor[s]] > 0.005;
          }
        }
      }
    }
  }
  EXPECT_GT(pairs_seen, 20000u);
  EXPECT_GT(large_pairs_seen, 2000u);
}

}  // namespace
}  // namespace clinker::dem
