// The encoder's huge-page advice (codec/enc/enc_memory.h): values are what
// a plain resize gives, and on Linux the advised range is what the kernel
// records as advised. The kernel's own account is the reference: the
// mapping holding the block's middle carries smaps' "hg" flag (set only by
// MADV_HUGEPAGE, whatever the system's mode), and that mapping lies inside
// the block, so advice that does nothing, or that reaches past the block's
// ends, fails the test.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include "codec/enc/enc_memory.h"

namespace {

// The system's transparent huge page mode, the bracketed word of
// /sys/kernel/mm/transparent_hugepage/enabled; empty where there is none.
std::string HugePageMode() {
  std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t open = text.find('['), close = text.find(']');
  return open == std::string::npos || close == std::string::npos ? "" : text.substr(open + 1, close - open - 1);
}

// The smaps entry of the mapping that holds `address`: its range and its
// VmFlags line; found false when there is none (or no VmFlags field).
struct Mapping {
  bool found = false;
  uintptr_t begin = 0, end = 0;
  std::string flags;
};

Mapping MappingOf(const void* address) {
  std::ifstream in("/proc/self/smaps");
  const uintptr_t at = uintptr_t(address);
  std::string line;
  Mapping current;
  bool inside = false;
  while (std::getline(in, line)) {
    uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> begin >> dash >> end && dash == '-' && line.find(':') > line.find(' ')) {
      inside = begin <= at && at < end;
      current.begin = begin;
      current.end = end;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) {
      current.found = true;
      current.flags = " " + line.substr(8) + " ";
      return current;
    }
  }
  return Mapping();
}

// The advice on [data, data + bytes): recorded, and only inside the block.
void ExpectAdvisedInside(const void* data, size_t bytes, const char* what) {
  const uintptr_t first = uintptr_t(data), last = first + bytes;
  const Mapping m = MappingOf(static_cast<const char*>(data) + bytes / 2);
  if (!m.found) GTEST_SKIP() << "no VmFlags in /proc/self/smaps here";
  EXPECT_NE(m.flags.find(" hg "), std::string::npos) << what << ": flags" << m.flags;
  EXPECT_GE(m.begin, first) << what << ": the advice starts before the block";
  EXPECT_LE(m.end, last) << what << ": the advice ends after the block";
}

TEST(MemoryAdvice, VectorHoldsTheValuesOfAPlainResize) {
  for (size_t count : {size_t(0), size_t(5), size_t(3) << 20, (size_t(5) << 20) + 3}) {
    std::vector<double> v;
    mpca::enc::ResizeWithHugePages(v, count);
    ASSERT_EQ(v.size(), count);
    for (size_t i = 0; i < count; i += 4099) ASSERT_EQ(v[i], 0.0) << i;
    if (count) EXPECT_EQ(v.back(), 0.0);
  }
}

TEST(MemoryAdvice, LargeBlocksAreAdvisedInsideThemselves) {
  if (HugePageMode().empty()) GTEST_SKIP() << "no transparent huge pages here: nothing to advise";
  Eigen::MatrixXd m;
  m.resize(3 * 40000 + 7, 200);  // 192 MB, not a multiple of 2 MiB: mmapped on its own by malloc
  mpca::enc::AdviseHugePagesFor(m);
  ExpectAdvisedInside(m.data(), size_t(m.size()) * sizeof(double), "matrix");
  m.setZero();
  EXPECT_EQ(m(m.rows() - 1, m.cols() - 1), 0.0);

  std::vector<float> v;
  mpca::enc::ResizeWithHugePages(v, (size_t(64) << 20) + 5);  // 256 MB
  ExpectAdvisedInside(v.data(), v.size() * sizeof(float), "vector");
}

TEST(MemoryAdvice, SmallAndEmptyBlocksAreLeftAlone) {
  mpca::enc::AdviseHugePages(nullptr, size_t(1) << 30);
  // Under 8 MiB: no advice (the saving is small, and such a block often
  // lives in a heap arena).
  std::vector<char> small(size_t(6) << 20);
  mpca::enc::AdviseHugePages(small.data(), small.size());
  const Mapping m = MappingOf(small.data() + small.size() / 2);
  if (m.found) EXPECT_EQ(m.flags.find(" hg "), std::string::npos) << m.flags;
  small.back() = 1;
  EXPECT_EQ(small.back(), 1);
}

}  // namespace
