// The encoder's huge-page advice (codec/enc/enc_memory.h): values are what
// a plain resize gives, and on Linux the advised block is what the kernel
// will back with 2 MiB pages. The kernel's own account (/proc/self/smaps,
// "THPeligible") is the reference: under the usual "madvise" setting a block
// nobody advised reads 0 there, so a no-op AdviseHugePages fails the test.
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cstdint>
#include <fstream>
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

// smaps' THPeligible for the mapping that holds `address`: 1, 0, or -1
// when the mapping or the field is not found.
int ThpEligible(const void* address) {
  std::ifstream in("/proc/self/smaps");
  const uintptr_t at = uintptr_t(address);
  std::string line;
  bool inside = false;
  while (std::getline(in, line)) {
    uintptr_t begin = 0, end = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> begin >> dash >> end && dash == '-') {
      inside = begin <= at && at < end;
      continue;
    }
    if (inside && line.rfind("THPeligible:", 0) == 0) return std::stoi(line.substr(12));
  }
  return -1;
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

TEST(MemoryAdvice, LargeBlocksAreEligibleForHugePages) {
  const std::string mode = HugePageMode();
  if (mode != "madvise" && mode != "always")
    GTEST_SKIP() << "transparent huge pages are '" << mode << "' here: nothing to advise";
  Eigen::MatrixXd m;
  m.resize(3 * 40000, 200);  // 192 MB: mmapped on its own by malloc
  mpca::enc::AdviseHugePagesFor(m);
  m.setZero();
  // The middle of the block, which lies inside its 2 MiB-aligned interior.
  EXPECT_EQ(ThpEligible(m.data() + m.size() / 2), 1) << "mode " << mode;

  std::vector<float> v;
  mpca::enc::ResizeWithHugePages(v, size_t(64) << 20);  // 256 MB
  EXPECT_EQ(ThpEligible(v.data() + v.size() / 2), 1) << "mode " << mode;
}

TEST(MemoryAdvice, SmallAndEmptyBlocksAreLeftAlone) {
  // Nothing to check in the kernel for these: they must simply not fault.
  mpca::enc::AdviseHugePages(nullptr, size_t(1) << 30);
  std::vector<char> small(1 << 20);
  mpca::enc::AdviseHugePages(small.data(), small.size());
  small.back() = 1;
  EXPECT_EQ(small.back(), 1);
}

}  // namespace
