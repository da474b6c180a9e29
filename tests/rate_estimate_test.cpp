// EstimateBits, which every K, step and decomposition choice is ranked by,
// against an independent count: the zero-order entropy of each predictor's
// residuals, counted in a std::map, plus 16 bits per distinct value, least
// over the predictors. Arrays cover both ways the estimate counts (a table
// for values close together, sorting for spread ones), short and long,
// with values beyond the table's range.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "codec/enc/enc_int_stream.h"

using namespace mpca::enc;

namespace {

double Reference(const QuantizedArray& a) {
  double best = INFINITY;
  for (int predictor = 0; predictor < 3; ++predictor) {
    std::map<int64_t, size_t> counts;
    for (uint32_t run = 0; run < a.runs; ++run)
      for (uint32_t i = 0; i < a.run_length; ++i) {
        const auto at = [&](uint32_t j) { return int64_t(a.values[size_t(run) * a.run_length + j]); };
        int64_t prediction = 0;
        if (predictor == 1 && i >= 1) prediction = at(i - 1);
        if (predictor == 2 && i == 1) prediction = at(0);
        if (predictor == 2 && i >= 2) prediction = 2 * at(i - 1) - at(i - 2);
        ++counts[at(i) - prediction];
      }
    const double n = double(a.values.size());
    double bits = 0;
    for (const auto& [value, count] : counts) bits -= double(count) * std::log2(double(count) / n);
    best = std::min(best, bits + 16.0 * double(counts.size()));
  }
  return best;
}

QuantizedArray Array(uint32_t runs, uint32_t length, double spread, int outliers, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0, spread);
  QuantizedArray a;
  a.runs = runs;
  a.run_length = length;
  a.steps.assign(runs, 1.0f);
  double walk = 0;
  for (size_t i = 0; i < size_t(runs) * length; ++i) {
    walk += normal(rng);  // a random walk: delta and linear prediction differ from none
    a.values.push_back(int32_t(std::lround(walk)));
  }
  for (int o = 0; o < outliers; ++o) a.values[size_t(rng()) % a.values.size()] = (o % 2 ? -1 : 1) * int32_t(5000 + 977 * o);
  return a;
}

TEST(RateEstimate, MatchesAnIndependentEntropyCount) {
  struct Case { uint32_t runs, length; double spread; int outliers; };
  const Case cases[] = {
      {1, 6, 0.5, 0},      {3, 25, 1.0, 0},    {3, 75, 0.3, 0},     // short, close together
      {1, 40, 300.0, 0},   {2, 100, 1e4, 0},                          // short, spread far apart
      {3, 1000, 2.0, 0},   {3, 3000, 20.0, 7}, {1, 5000, 0.8, 40},   // long, with values beyond 4096
      {1, 200, 3e5, 0},
  };
  uint32_t seed = 1;
  for (const Case& c : cases) {
    const QuantizedArray a = Array(c.runs, c.length, c.spread, c.outliers, seed++);
    SCOPED_TRACE(testing::Message() << c.runs << " x " << c.length << ", spread " << c.spread);
    EXPECT_DOUBLE_EQ(EstimateBits(a), Reference(a));
  }
  QuantizedArray constant;  // one value: no information, one symbol's table
  constant.runs = 1;
  constant.run_length = 50;
  constant.steps = {1.0f};
  constant.values.assign(50, -3);
  EXPECT_DOUBLE_EQ(EstimateBits(constant), 16.0);
  // Close together, all beyond the counting table (lo > hi there), on
  // either side.
  for (int32_t base : {-100000, 100000}) {
    QuantizedArray far;
    far.runs = 1;
    far.run_length = 300;
    far.steps = {1.0f};
    for (int32_t i = 0; i < 300; ++i) far.values.push_back(base + i % 7 + (i % 5 == 0 ? 3 * i : 0));
    EXPECT_DOUBLE_EQ(EstimateBits(far), Reference(far)) << base;
  }
}

}  // namespace
