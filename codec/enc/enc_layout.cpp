#include "codec/enc/enc_layout.h"

#include <algorithm>
#include <stdexcept>

#include "codec/enc/enc_clip_grams.h"
#include "codec/enc/enc_memory.h"
#include "codec/enc/enc_parallel.h"
#include "codec/enc/enc_quantize.h"

namespace mpca::enc {

std::vector<PartReport> ReportParts(const Animation& a, const Animation& d, const std::vector<PartData>& parts,
                                    const std::vector<int>& k) {
  std::vector<PartReport> out(parts.size());
  for (size_t p = 0; p < parts.size(); ++p) {
    const auto& vs = parts[p].membership.vertices;
    double err = 0, spread = 0;
    for (uint32_t f = 0; f < a.frame_count; ++f) {
      double c[3] = {0, 0, 0};
      for (uint32_t v : vs)
        for (int i = 0; i < 3; ++i) c[i] += a.Frame(f)[3 * v + uint32_t(i)];
      for (double& x : c) x /= double(vs.size());
      for (uint32_t v : vs)
        for (int i = 0; i < 3; ++i) {
          const double x = a.Frame(f)[3 * v + uint32_t(i)];
          err += (x - d.Frame(f)[3 * v + uint32_t(i)]) * (x - d.Frame(f)[3 * v + uint32_t(i)]);
          spread += (x - c[i]) * (x - c[i]);
        }
    }
    out[p].vertices = uint32_t(vs.size());
    out[p].shared = uint32_t(parts[p].membership.shared);
    out[p].components = uint32_t(k[p]);
    out[p].kg_percent = spread > 0 ? 100 * std::sqrt(err / spread) : 0;
  }
  return out;
}

std::shared_ptr<TimeSubspace> BasisOnly(const TimeSubspace& s) {
  auto basis = std::make_shared<TimeSubspace>();
  basis->v = s.v;
  basis->v_sum = s.v_sum;
  return basis;
}

GlobalFrames MakeGlobalFrames(const Animation& a, bool aligned, double budget, const EncodeOptions& o,
                              ClipGrams* grams) {
  GlobalFrames g;
  auto prepared = std::make_shared<Prepared>(Prepare(a, aligned, budget, /*remove_mean=*/false, 0, false, o.threads));
  auto subspace = std::make_shared<TimeSubspace>();
  // The subspace's centred Gram comes from the single pass's (shared in a
  // default encode, else made here the same way, so that the motion side's
  // files are the same alone or beside the single pass): from these frames
  // less the mean the single pass removes, a block at a time.
  ClipGrams alone;
  ClipGrams& source = grams ? *grams : alone;
  const Eigen::MatrixXd& y = prepared->y;
  const FrameGramSource gram = [&]() -> std::shared_ptr<const Eigen::MatrixXd> {
    const ClipGrams::Grams shared = source.Get(aligned, budget, y.rows(), y.cols(), [&] {
      const Eigen::VectorXd mean = QuantizedRowMeans(y, budget, 0, nullptr);  // Prepare's, for the single pass
      return GramsOfShiftedFrames(y, &mean);
    });
    return std::shared_ptr<const Eigen::MatrixXd>(shared, &shared->centred);
  };
  if (o.part_pca_subspace &&
      DominantTimeSubspace(prepared->y, kSubspaceShare * budget / prepared->amplification, subspace.get(), gram))
    g.subspace = std::move(subspace);
  g.prepared = std::move(prepared);
  return g;
}

GlobalFrames WithoutFrames(const GlobalFrames& f) {
  GlobalFrames kept;
  auto prepared = std::make_shared<Prepared>();
  prepared->alignment = f.prepared->alignment;
  prepared->mean = f.prepared->mean;
  prepared->amplification = f.prepared->amplification;
  kept.prepared = std::move(prepared);
  if (f.subspace) kept.subspace = BasisOnly(*f.subspace);
  return kept;
}

GlobalFrames WithFramesAgain(const Animation& a, double budget, const EncodeOptions& o, const GlobalFrames& kept) {
  GlobalFrames f;
  auto prepared = std::make_shared<Prepared>(Prepare(a, false, budget, /*remove_mean=*/false, 0, false, o.threads));
  if (kept.subspace) {
    auto subspace = std::make_shared<TimeSubspace>(*kept.subspace);
    subspace->z = prepared->y * subspace->v;  // as DominantTimeSubspace projects
    f.subspace = std::move(subspace);
  }
  f.prepared = std::move(prepared);
  return f;
}

double PrepareOwnFrames(const Animation& a, bool similarity, double budget, double noise_step, PartData* d) {
  const double share = budget * double(d->membership.vertices.size()) / a.vertex_count;
  d->own_alignment = true;
  d->similarity = similarity;
  const Animation sub = SubAnimation(a, d->membership.vertices);
  Prepared prepared = Prepare(sub, true, share, /*remove_mean=*/false, noise_step, similarity);
  d->y = std::move(prepared.y);
  d->alignment = std::move(prepared.alignment);
  d->amplification = prepared.amplification;
  d->mean = RemoveMean(d->y, share, noise_step);
  return EstimateBits(d->mean) + EstimateBits(d->alignment);
}

PartCandidate BuildPart(const Animation& a, const Prepared& global, const TimeSubspace* subspace, bool own_alignment,
                        bool similarity, double budget, double noise_step, bool keep_subspace, PartData* d,
                        bool frames_ready, Eigen::Index sketch_width) {
  // One part holding the whole mesh may need every component (noise, long
  // rich clips); parts of a decomposition are capped to bound the bases.
  const bool whole_mesh = d->membership.vertices.size() == a.vertex_count;
  const uint32_t n = a.vertex_count, m = a.frame_count;
  const uint32_t np = uint32_t(d->membership.vertices.size());
  const double share = budget * np / n;
  if (own_alignment) {
    if (!frames_ready) PrepareOwnFrames(a, similarity, budget, noise_step, d);
  } else {
    d->own_alignment = false;
    d->similarity = false;
    d->y.resize(3 * Eigen::Index(np), m);
    AdviseHugePagesFor(d->y);
    for (uint32_t i = 0; i < np; ++i) d->y.middleRows(3 * i, 3) = global.y.middleRows(3 * d->membership.vertices[i], 3);
    d->alignment = QuantizedArray();
    d->amplification = global.amplification;
    d->mean = RemoveMean(d->y, share, noise_step);
  }
  const int wanted = whole_mesh ? -1 : kMaxPartComponents;
  if (!own_alignment) d->own_subspace.reset();
  // Own maps move the part out of the clip's subspace; rebuilt with them
  // requantized, it is solved in the subspace of its own last full solve.
  const bool own_projected = own_alignment && d->own_subspace;
  const bool projected = subspace && !own_alignment;
  if (projected && subspace->z.rows() != global.y.rows())
    throw std::logic_error("BuildPart: the subspace has no projection of these frames");
  if (own_projected) {
    const Eigen::MatrixXd z = d->y * d->own_subspace->v;
    d->pca = ProjectedPca(z, d->own_subspace->v, d->y.squaredNorm(), wanted, &d->bases);
  } else if (projected) {
    // The part's rows of the projected global frames, less its quantized
    // mean (a constant per row, which projects onto V^T 1).
    const Eigen::Index j = subspace->v.cols();
    Eigen::MatrixXd z(3 * Eigen::Index(np), j);
    for (uint32_t i = 0; i < np; ++i)
      for (uint32_t c = 0; c < 3; ++c) {
        const double mean = Dequantize(d->mean.values[size_t(c) * np + i], d->mean.steps[c]);
        z.row(3 * i + c) = subspace->z.row(3 * Eigen::Index(d->membership.vertices[i]) + c) -
                           mean * subspace->v_sum.transpose();
      }
    d->pca = ProjectedPca(z, subspace->v, d->y.squaredNorm(), wanted, &d->bases);
  }
  TimeSubspace sketch;
  const bool sketched = own_alignment && !own_projected && !whole_mesh && sketch_width > 0 &&
                        SketchedTimeSubspace(d->y, sketch_width, &sketch);
  d->sketched = sketched;
  if (sketched) d->pca = ProjectedPca(sketch.z, sketch.v, d->y.squaredNorm(), wanted, &d->bases);
  else if (!projected && !own_projected) d->pca = ComputeGramPca(d->y, wanted);
  const int kmax = whole_mesh ? d->pca.rank : std::min(d->pca.rank, kMaxPartComponents);
  if (!projected && !own_projected && !sketched) d->bases = SpatialBases(d->y, d->pca, kmax);  // ProjectedPca wrote them
  if (own_alignment && keep_subspace && !own_projected) {
    // Kept for the rebuilds where it saves work (at least 128 frames, at
    // most half of them in the subspace), as the clip's subspace is.
    auto basis = std::make_shared<TimeSubspace>();
    if (SubspaceOfTimeVectors(d->pca.time, std::min<Eigen::Index>(d->pca.time.cols(), d->pca.rank), basis.get()))
      d->own_subspace = std::move(basis);
  }
  PartCandidate c{np, &d->pca, &d->bases, kmax, EstimateBits(d->mean) + (own_alignment ? EstimateBits(d->alignment) : 0),
                  d->amplification};
  // Noise of the maps and mean at equal slope: one noise_step^2 / 12 per value.
  const double map_values = own_alignment ? double(d->alignment.runs) * m : 0;
  if (noise_step > 0) {
    c.fixed_distortion = (3.0 * np + map_values) * noise_step * noise_step / 12;
    c.fixed_values = 3.0 * np + map_values;
    c.fixed_step = noise_step;
  }
  return c;
}

double PartTableBits(const std::vector<PartData>& parts, uint32_t n) {
  double memberships = 0;
  for (const PartData& d : parts) memberships += double(d.membership.vertices.size());
  return 2.0 * n + 16.0 * std::max(0.0, memberships - n) + 72.0 * double(parts.size());
}

double LayoutBits(const Layout& l, const QuantizedArray& global_maps, uint32_t vertex_count) {
  return l.alloc.bits + (l.aligned ? EstimateBits(global_maps) : 0) + PartTableBits(l.parts, vertex_count);
}

Layout BuildLayout(const Animation& a, const MeshGraph& graph, Segmentation seg, bool aligned,
                   const GlobalFrames& frames, const EncodeOptions& o, double budget) {
  Layout l;
  l.seg = std::move(seg);
  l.aligned = aligned;
  l.frames = frames;
  std::vector<PartMembership> memberships = BuildMemberships(graph, l.seg.part_of_group, l.seg.part_count, o.overlap);
  l.parts.resize(l.seg.part_count);
  l.candidates.resize(l.seg.part_count);
  const bool own_similarity = o.align == Alignment::kSimilarity;
  // Parts are independent; layouts scored side by side nest this loop (a
  // few more threads than cores for a moment, the same bytes).
  ParallelFor(l.seg.part_count, o.threads, [&](size_t p) {
    l.parts[p].membership = std::move(memberships[p]);
    l.candidates[p] = BuildPart(a, *frames.prepared, frames.subspace.get(), own_similarity, own_similarity, budget, 0,
                                o.part_pca_subspace, &l.parts[p]);
    // The frames are not needed again until EncodeLayout requantizes,
    // which rebuilds them: a scored layout keeps only its PCAs and bases.
    l.parts[p].y = Eigen::MatrixXd();
  });
  l.alloc = AllocateComponents(l.candidates, a.frame_count, kPartsAim * budget * (1 - kAlignShare - kMeanShare), o.threads);
  l.bits = LayoutBits(l, frames.prepared->alignment, a.vertex_count);
  l.bits_unmapped = l.bits;
  return l;
}

}  // namespace mpca::enc
