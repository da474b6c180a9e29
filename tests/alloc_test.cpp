// What the runtime decoder allocates, counted at malloc itself (operator
// new, zstd and Draco all end there), not only at operator new: decoding a
// frame allocates nothing; opening a file allocates only through the
// caller's hook, except Draco's scratch, which is freed before
// mpca_decoder_create returns (spec/mpca_format.md §6).
//
// malloc is interposed with glibc's __libc_* entry points, which a
// sanitizer's own interposition forbids: under ASan the tests skip.
#include <malloc.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "codec/enc/encoder.h"
#include "mpca/mpca.h"
#include "tests/test_support.h"

#if defined(__SANITIZE_ADDRESS__)
#define MPCA_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(memory_sanitizer) || __has_feature(thread_sanitizer)
#define MPCA_SANITIZED 1
#endif
#endif

namespace {
std::atomic<size_t> g_calls{0};
std::atomic<long long> g_live{0};  // bytes live outside the hook
thread_local bool g_counting = false;  // only the test's own thread, between Start and Stop
thread_local bool g_in_hook = false;

[[maybe_unused]] void Counted(void* p) {
  if (p && g_counting && !g_in_hook) {
    ++g_calls;
    g_live += (long long)malloc_usable_size(p);
  }
}
[[maybe_unused]] void Uncounted(void* p) {
  if (p && g_counting && !g_in_hook) g_live -= (long long)malloc_usable_size(p);
}

void Start() {
  g_calls = 0;
  g_live = 0;
  g_counting = true;
}
void Stop() { g_counting = false; }

// A hook that does not count itself.
mpca_allocator Hook(size_t* calls) {
  return {calls,
          [](void* opaque, size_t size) {
            ++*static_cast<size_t*>(opaque);
            g_in_hook = true;
            void* p = std::malloc(size);
            g_in_hook = false;
            return p;
          },
          [](void*, void* p) {
            g_in_hook = true;
            std::free(p);
            g_in_hook = false;
          }};
}
}  // namespace

#ifndef MPCA_SANITIZED
extern "C" {
void* __libc_malloc(size_t);
void* __libc_calloc(size_t, size_t);
void* __libc_realloc(void*, size_t);
void* __libc_memalign(size_t, size_t);
void __libc_free(void*);

void* malloc(size_t n) {
  void* p = __libc_malloc(n);
  Counted(p);
  return p;
}
void* calloc(size_t n, size_t size) {
  void* p = __libc_calloc(n, size);
  Counted(p);
  return p;
}
void* realloc(void* old, size_t n) {
  Uncounted(old);
  void* p = __libc_realloc(old, n);
  Counted(p);
  return p;
}
void* memalign(size_t alignment, size_t n) {
  void* p = __libc_memalign(alignment, n);
  Counted(p);
  return p;
}
void* aligned_alloc(size_t alignment, size_t n) { return memalign(alignment, n); }
int posix_memalign(void** out, size_t alignment, size_t n) {
  *out = memalign(alignment, n);
  return *out || n == 0 ? 0 : ENOMEM;
}
void free(void* p) {
  Uncounted(p);
  __libc_free(p);
}
}
#endif

namespace {

class MallocCount : public ::testing::Test {
 protected:
  void SetUp() override {
#ifdef MPCA_SANITIZED
    GTEST_SKIP() << "malloc cannot be interposed under a sanitizer";
#endif
  }
};

std::vector<uint8_t> EncodeFile(bool with_triangles) {
  mpca::Animation a = mpca::test::MediumCreature();
  if (!with_triangles) a.triangles.clear();  // TOPO coder 0: no Draco
  return mpca::Encode(a, {}).bytes;
}

}  // namespace

TEST_F(MallocCount, DecodingFramesCallsNoAllocator) {
  const std::vector<uint8_t> bytes = EncodeFile(true);
  size_t hooked = 0;
  const mpca_allocator hook = Hook(&hooked);
  mpca_decoder* d = nullptr;
  ASSERT_EQ(mpca_decoder_create(bytes.data(), bytes.size(), &hook, nullptr, &d), MPCA_OK);
  mpca_info info;
  ASSERT_EQ(mpca_decoder_info(d, &info), MPCA_OK);
  std::vector<float> out(size_t(info.vertex_count) * 3), normals(out.size());
  const size_t hooked_before = hooked;
  Start();
  for (uint32_t f = 0; f < info.frame_count; ++f) {
    ASSERT_EQ(mpca_decoder_decode_frame(d, f, out.data(), 12, out.size() * 4), MPCA_OK);
    ASSERT_EQ(mpca_decoder_decode_time(d, f / double(info.frames_per_second), out.data(), 12, out.size() * 4), MPCA_OK);
    ASSERT_EQ(mpca_decoder_normals(d, out.data(), 12, out.size() * 4, normals.data(), 12, normals.size() * 4), MPCA_OK);
  }
  Stop();
  EXPECT_EQ(g_calls.load(), 0u) << "malloc calls while decoding frames";
  EXPECT_EQ(hooked, hooked_before);
  mpca_decoder_destroy(d);
}

// Opens `bytes` through the counting hook, counting malloc meanwhile.
mpca_decoder* OpenCounted(const std::vector<uint8_t>& bytes, size_t* hooked) {
  const mpca_allocator hook = Hook(hooked);
  mpca_decoder* d = nullptr;
  Start();
  const mpca_status s = mpca_decoder_create(bytes.data(), bytes.size(), &hook, nullptr, &d);
  Stop();
  EXPECT_EQ(s, MPCA_OK);
  return d;
}

TEST_F(MallocCount, OpeningWithoutDracoAllocatesOnlyThroughTheHook) {
  size_t hooked = 0;
  mpca_decoder* d = OpenCounted(EncodeFile(false), &hooked);
  ASSERT_NE(d, nullptr);
  EXPECT_GT(hooked, 0u);
  EXPECT_EQ(g_calls.load(), 0u) << "malloc calls outside the hook (zstd, std containers)";
  mpca_decoder_destroy(d);
}

TEST_F(MallocCount, DracoScratchIsFreedBeforeCreateReturns) {
  size_t hooked = 0;
  mpca_decoder* d = OpenCounted(EncodeFile(true), &hooked);
  ASSERT_NE(d, nullptr);
  EXPECT_GT(g_calls.load(), 0u) << "Draco was expected to allocate (the premise of this test)";
  EXPECT_EQ(g_live.load(), 0) << "bytes still held outside the hook after create";
  mpca_decoder_destroy(d);
}
