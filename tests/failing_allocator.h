// An mpca_allocator that refuses its k-th request (fail_at) and counts the
// blocks still live: tests refuse every allocation of an open in turn and
// check that each fails cleanly with nothing leaked.
#pragma once
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "mpca/mpca.h"

namespace mpca::test {

struct FailingAllocator {
  uint64_t requests = 0, fail_at = UINT64_MAX, live = 0;
  mpca_allocator hook() {
    return {this,
            [](void* self, size_t size) -> void* {
              auto* t = static_cast<FailingAllocator*>(self);
              if (++t->requests == t->fail_at) return nullptr;
              auto* block = static_cast<size_t*>(std::malloc(size + 16));
              if (!block) return nullptr;
              block[0] = size;
              ++t->live;
              return block + 2;
            },
            [](void* self, void* p) {
              if (!p) return;
              --static_cast<FailingAllocator*>(self)->live;
              std::free(static_cast<size_t*>(p) - 2);
            }};
  }
};

// Opens `file` with every allocation refused in turn: each open fails
// cleanly (OUT_OF_MEMORY) with every block given back, and with no
// refusal it opens with every block given back too.
inline void ExpectEveryRefusedAllocationFailsCleanly(const std::vector<uint8_t>& file) {
  FailingAllocator all;
  mpca_allocator hook = all.hook();
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(file.data(), file.size(), &hook, nullptr, &d), MPCA_OK);
  mpca_decoder_destroy(d);
  ASSERT_EQ(all.live, 0u);
  const uint64_t requests = all.requests;
  ASSERT_GT(requests, 20u);
  for (uint64_t k = 1; k <= requests; ++k) {
    FailingAllocator t;
    t.fail_at = k;
    mpca_allocator failing = t.hook();
    d = nullptr;
    const mpca_status s = mpca_decoder_create(file.data(), file.size(), &failing, nullptr, &d);
    mpca_decoder_destroy(d);
    EXPECT_EQ(s, MPCA_ERROR_OUT_OF_MEMORY) << "allocation " << k << " of " << requests;
    EXPECT_EQ(t.live, 0u) << "allocation " << k;
  }
}

}  // namespace mpca::test
