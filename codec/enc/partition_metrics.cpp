#include "codec/enc/partition_metrics.h"

#include <cmath>
#include <map>
#include <stdexcept>

namespace mpca {
namespace {

struct Contingency {
  std::map<std::pair<uint32_t, uint32_t>, double> cells;
  std::map<uint32_t, double> rows, cols;
  double n = 0;
};

Contingency Count(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  if (a.size() != b.size()) throw std::invalid_argument("partitions of different sizes");
  Contingency c;
  for (size_t i = 0; i < a.size(); ++i) {
    c.cells[{a[i], b[i]}] += 1;
    c.rows[a[i]] += 1;
    c.cols[b[i]] += 1;
  }
  c.n = double(a.size());
  return c;
}

double Pairs(double x) { return x * (x - 1) / 2; }

}  // namespace

double AdjustedRandIndex(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  Contingency c = Count(a, b);
  double index = 0, sum_rows = 0, sum_cols = 0;
  for (const auto& [k, v] : c.cells) index += Pairs(v);
  for (const auto& [k, v] : c.rows) sum_rows += Pairs(v);
  for (const auto& [k, v] : c.cols) sum_cols += Pairs(v);
  const double expected = sum_rows * sum_cols / Pairs(c.n);
  const double maximum = (sum_rows + sum_cols) / 2;
  return maximum == expected ? 1.0 : (index - expected) / (maximum - expected);
}

double NormalizedMutualInformation(const std::vector<uint32_t>& a, const std::vector<uint32_t>& b) {
  Contingency c = Count(a, b);
  double mi = 0, ha = 0, hb = 0;
  for (const auto& [k, v] : c.cells) mi += v / c.n * std::log(v * c.n / (c.rows[k.first] * c.cols[k.second]));
  for (const auto& [k, v] : c.rows) ha -= v / c.n * std::log(v / c.n);
  for (const auto& [k, v] : c.cols) hb -= v / c.n * std::log(v / c.n);
  return ha + hb > 0 ? 2 * mi / (ha + hb) : 1.0;
}

}  // namespace mpca
