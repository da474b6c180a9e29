// Helpers shared by the test programs.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "codec/common/animation.h"
#include "mpca/mpca.h"

namespace mpca::test {

// ../shared/corpus, or "" when absent (tests then GTEST_SKIP with a message).
std::string SharedCorpus();

// A fresh empty directory under the system temp folder, removed at exit.
std::string TempDir(const std::string& name);

// The small generated animation used by format and golden tests (one
// part pays there: it codes as version 1.0).
Animation SmallCreature();
// The demo's creature, large enough for parts to pay (version 2.0).
Animation MediumCreature();

// Counts the bytes the decoder holds through its allocator hook.
struct TrackingAllocator {
  size_t current = 0, peak = 0;
  mpca_allocator hook() {
    return {this,
            [](void* self, size_t size) -> void* {
              auto* t = static_cast<TrackingAllocator*>(self);
              auto* block = static_cast<size_t*>(std::malloc(size + 16));
              if (!block) return nullptr;
              block[0] = size;
              t->current += size;
              t->peak = std::max(t->peak, t->current);
              return block + 2;
            },
            [](void* self, void* p) {
              if (!p) return;
              auto* block = static_cast<size_t*>(p) - 2;
              static_cast<TrackingAllocator*>(self)->current -= block[0];
              std::free(block);
            }};
  }
};

// The status of opening `file` through the C API (the decoder destroyed).
inline mpca_status OpenStatus(const std::vector<uint8_t>& file) {
  mpca_decoder* d = nullptr;
  const mpca_status s = mpca_decoder_create(file.data(), file.size(), nullptr, nullptr, &d);
  mpca_decoder_destroy(d);
  return s;
}

// The status of opening `file` with the decoder's predictor 3 and 4 work
// bound (spec section 6) lowered to `limit` neighbour visits.
mpca_status OpenWithWorkLimit(const std::vector<uint8_t>& file, uint64_t limit);

// Two files decode to the same frames, bit for bit (a lossless coding
// tool against the same encode without it).
void ExpectSameFrames(const std::vector<uint8_t>& a, const std::vector<uint8_t>& b);

// Names of the corpus entries in manifest.json (empty without the corpus).
std::vector<std::string> CorpusEntries();

// Vertex order check independent of the codec's own error report: how many
// decoded vertices of `frame` lie strictly nearer to a different input
// vertex than to the input vertex of their own index (a permutation or a
// swap of vertices farther apart than the coding error makes this > 0).
size_t VerticesNearerToAnother(const Animation& input, const float* decoded_frame, uint32_t frame);

}  // namespace mpca::test

#define MPCA_REQUIRE_CORPUS()                                                        \
  do {                                                                               \
    if (mpca::test::SharedCorpus().empty())                                          \
      GTEST_SKIP() << "../shared/corpus is absent: corpus test skipped";             \
  } while (0)
