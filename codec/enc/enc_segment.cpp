#include "codec/enc/enc_segment.h"

#include "codec/common/metrics.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <queue>

namespace mpca::enc {
namespace {

// Region growing over `analysis` (subset-local indices). Returns a part
// label per subset element, labels 0..count-1.
std::vector<uint32_t> Grow(const MotionAnalysis& an, double threshold, uint32_t* count) {
  const uint32_t n = uint32_t(an.neighbours.size());
  std::vector<uint32_t> label(n, UINT32_MAX);
  // Seeds in order of how alike a vertex is to its ring: interior first.
  std::vector<double> interior(n, 0);
  for (uint32_t s = 0; s < n; ++s) {
    double sum = 0;
    for (double v : an.similarity[s]) sum += v;
    interior[s] = an.similarity[s].empty() ? 0 : sum / double(an.similarity[s].size());
  }
  std::vector<uint32_t> seeds(n);
  std::iota(seeds.begin(), seeds.end(), 0u);
  std::stable_sort(seeds.begin(), seeds.end(), [&](uint32_t x, uint32_t y) { return interior[x] > interior[y]; });
  *count = 0;
  std::vector<uint32_t> queue;
  for (uint32_t seed : seeds) {
    if (label[seed] != UINT32_MAX) continue;
    const uint32_t part = (*count)++;
    label[seed] = part;
    queue.assign(1, seed);
    for (size_t head = 0; head < queue.size(); ++head) {
      const uint32_t s = queue[head];
      for (uint32_t t : an.neighbours[s]) {
        if (label[t] != UINT32_MAX) continue;
        // Mean similarity of t to its neighbours already in this part.
        double sum = 0;
        int k = 0;
        for (size_t e = 0; e < an.neighbours[t].size(); ++e)
          if (label[an.neighbours[t][e]] == part) { sum += an.similarity[t][e]; ++k; }
        if (k && sum / k > threshold) {
          label[t] = part;
          queue.push_back(t);
        }
      }
    }
  }
  return label;
}

// Merges parts under min_size: into the neighbouring part with the highest
// mean boundary similarity when it exceeds the merge threshold, otherwise
// (smallest parts) into the neighbour sharing the longest boundary.
// Isolated fragments stay for the component-level merge.
void MergeFragments(const MotionAnalysis& an, std::vector<uint32_t>& label, uint32_t& count, size_t min_size,
                    double merge_threshold) {
  for (int round = 0; round < 64; ++round) {
    std::vector<size_t> size(count, 0);
    for (uint32_t l : label) ++size[l];
    std::vector<uint32_t> order(count);
    std::iota(order.begin(), order.end(), 0u);
    std::sort(order.begin(), order.end(), [&](uint32_t x, uint32_t y) { return size[x] < size[y]; });
    bool merged = false;
    for (uint32_t p : order) {
      if (size[p] == 0 || size[p] >= min_size) continue;
      std::map<uint32_t, std::pair<double, int>> border;  // neighbour part -> (similarity sum, edges)
      for (uint32_t s = 0; s < label.size(); ++s) {
        if (label[s] != p) continue;
        for (size_t e = 0; e < an.neighbours[s].size(); ++e) {
          uint32_t q = label[an.neighbours[s][e]];
          if (q == p) continue;
          border[q].first += an.similarity[s][e];
          border[q].second += 1;
        }
      }
      if (border.empty()) continue;
      uint32_t best = UINT32_MAX, longest = UINT32_MAX;
      double best_similarity = -INFINITY;
      int longest_edges = 0;
      for (const auto& [q, v] : border) {
        double mean = v.first / v.second;
        if (mean > best_similarity) { best_similarity = mean; best = q; }
        if (v.second > longest_edges) { longest_edges = v.second; longest = q; }
      }
      const uint32_t target = best_similarity > merge_threshold ? best : longest;
      for (uint32_t& l : label) if (l == p) l = target;
      size[target] += size[p];
      size[p] = 0;
      merged = true;
    }
    // Relabel densely.
    std::vector<uint32_t> remap(count, UINT32_MAX);
    uint32_t next = 0;
    for (uint32_t& l : label) {
      if (remap[l] == UINT32_MAX) remap[l] = next++;
      l = remap[l];
    }
    count = next;
    if (!merged) break;
  }
}

// The q-quantile of the subset's edge similarities (each edge once).
double SimilarityQuantile(const MotionAnalysis& an, double q) {
  std::vector<double> all;
  for (uint32_t s = 0; s < an.neighbours.size(); ++s)
    for (size_t e = 0; e < an.neighbours[s].size(); ++e)
      if (an.neighbours[s][e] > s) all.push_back(an.similarity[s][e]);
  if (all.empty()) return 1;
  const size_t at = std::min(all.size() - 1, size_t(q * double(all.size())));
  std::nth_element(all.begin(), all.begin() + std::ptrdiff_t(at), all.end());
  return all[at];
}

// Grows and merges inside `subset`; writes global part labels from *next.
MotionAnalysis Analyse(AnalysisCache* cache, const Animation& a, const MeshGraph& g,
                       const std::vector<uint32_t>& subset, double diagonal, const MotionOptions& o) {
  return cache ? cache->Analyse(a, g, subset, diagonal, o) : AnalyseMotion(a, g, subset, diagonal, o);
}

void DecomposeSubset(const Animation& a, const MeshGraph& g, const std::vector<uint32_t>& subset,
                     double diagonal, size_t min_size, const MotionOptions& o, std::vector<uint32_t>& part,
                     uint32_t* next, MotionAnalysis* analysis_out, AnalysisCache* cache) {
  MotionAnalysis an = Analyse(cache, a, g, subset, diagonal, o);
  uint32_t count = 0;
  const double threshold = o.grow_quantile > 0 ? SimilarityQuantile(an, o.grow_quantile) : o.grow_threshold;
  std::vector<uint32_t> label = Grow(an, threshold, &count);
  MergeFragments(an, label, count, min_size, o.merge_threshold);
  for (size_t s = 0; s < subset.size(); ++s) part[subset[s]] = *next + label[s];
  *next += count;
  if (analysis_out) *analysis_out = std::move(an);
}

Eigen::Vector3d Centroid(const Animation& a, const MeshGraph& g, const std::vector<uint32_t>& part, uint32_t p) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int k = 0;
  for (uint32_t x = 0; x < part.size(); ++x)
    if (part[x] == p) {
      const float* v = a.Frame(0) + 3 * g.representative[x];
      c += Eigen::Vector3d(v[0], v[1], v[2]);
      ++k;
    }
  return k ? Eigen::Vector3d(c / k) : c;
}

}  // namespace

MotionAnalysis AnalysisCache::Analyse(const Animation& a, const MeshGraph& g, const std::vector<uint32_t>& subset_in,
                                      double diagonal, const MotionOptions& o) {
  std::vector<uint32_t> subset = subset_in;  // all groups, spelt out, so both spellings share an entry
  if (subset.empty())
    for (uint32_t x = 0; x < g.group_count(); ++x) subset.push_back(x);
  const double thresholds[4] = {o.complexity_threshold, o.correlation_threshold, o.epsilon, o.analysis_energy};
  auto same = [&](const Entry& e) {
    return e.subset == subset && e.max_bases == o.max_analysis_bases && e.block_rows == o.analysis_block_rows &&
           std::equal(std::begin(thresholds), std::end(thresholds), std::begin(e.thresholds));
  };
  std::unique_lock<std::mutex> lock(mutex_);
  for (const Entry& e : entries_)
    if (same(e)) {
      const std::shared_future<MotionAnalysis> made = e.analysis;
      lock.unlock();  // wait outside the lock
      return made.get();
    }
  std::promise<MotionAnalysis> promise;
  entries_.push_back({subset, {thresholds[0], thresholds[1], thresholds[2], thresholds[3]}, o.max_analysis_bases,
                      o.analysis_block_rows, promise.get_future().share()});
  lock.unlock();
  try {
    MotionAnalysis analysis = AnalyseMotion(a, g, subset, diagonal, o);
    promise.set_value(analysis);
    return analysis;
  } catch (...) {
    promise.set_exception(std::current_exception());
    throw;
  }
}

Segmentation Segment(const Animation& a, const MeshGraph& g, const MotionOptions& o, int passes,
                     AnalysisCache* cache) {
  Segmentation seg;
  const uint32_t groups = uint32_t(g.group_count());
  const double diagonal = BoundingDiagonal(a);
  const size_t min_size = std::max<size_t>(4, size_t(std::ceil(o.min_part_fraction * groups)));
  seg.part_of_group.assign(groups, 0);
  seg.analysis = Analyse(cache, a, g, {}, diagonal, o);
  if (passes >= 2 && seg.analysis.analysis_bases > 0) {
    // Components are parts from the start; each is grown on its own.
    std::vector<std::vector<uint32_t>> by_component(g.component_count);
    for (uint32_t x = 0; x < groups; ++x) by_component[g.component[x]].push_back(x);
    uint32_t next = 0;
    for (const auto& members : by_component) {
      if (members.size() < 2 * min_size) {
        for (uint32_t x : members) seg.part_of_group[x] = next;
        ++next;
      } else {
        DecomposeSubset(a, g, members, diagonal, min_size, o, seg.part_of_group, &next, nullptr, cache);
      }
    }
    seg.part_count = next;
    if (passes >= 3) {  // large parts are analysed again, in their own frame
      const size_t split = std::max<size_t>(2 * min_size, size_t(o.split_fraction * groups));
      std::vector<std::vector<uint32_t>> members(seg.part_count);
      for (uint32_t x = 0; x < groups; ++x) members[seg.part_of_group[x]].push_back(x);
      uint32_t next3 = 0;
      std::vector<uint32_t> relabel(groups);
      for (const auto& list : members) {
        if (list.size() > split) {
          DecomposeSubset(a, g, list, diagonal, min_size, o, relabel, &next3, nullptr, cache);
        } else {
          for (uint32_t x : list) relabel[x] = next3;
          ++next3;
        }
      }
      seg.part_of_group = relabel;
      seg.part_count = next3;
    }
    // Fragments left without a neighbouring part (small components) join the
    // part whose centroid is nearest in the first frame.
    for (bool changed = true; changed && seg.part_count > 1;) {
      changed = false;
      std::vector<size_t> size(seg.part_count, 0);
      for (uint32_t p : seg.part_of_group) ++size[p];
      uint32_t smallest = uint32_t(std::min_element(size.begin(), size.end()) - size.begin());
      if (size[smallest] >= min_size) break;
      Eigen::Vector3d c = Centroid(a, g, seg.part_of_group, smallest);
      uint32_t nearest = UINT32_MAX;
      double best = INFINITY;
      for (uint32_t q = 0; q < seg.part_count; ++q) {
        if (q == smallest || size[q] == 0) continue;
        double d = (Centroid(a, g, seg.part_of_group, q) - c).norm();
        if (d < best) { best = d; nearest = q; }
      }
      for (uint32_t& p : seg.part_of_group) {
        if (p == smallest) p = nearest;
        if (p > smallest) --p;  // keep labels dense
      }
      --seg.part_count;
      changed = true;
    }
  } else {
    seg.part_count = 1;
  }
  seg.part_of_vertex.resize(a.vertex_count);
  seg.complexity.resize(a.vertex_count);
  for (uint32_t v = 0; v < a.vertex_count; ++v) {
    seg.part_of_vertex[v] = seg.part_of_group[g.group_of[v]];
    seg.complexity[v] = seg.analysis.complexity.empty() ? 0 : seg.analysis.complexity[g.group_of[v]];
  }
  return seg;
}

}  // namespace mpca::enc
