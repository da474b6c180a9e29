#include "codec/enc/enc_align.h"

#include "codec/enc/enc_parallel.h"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <cmath>

namespace mpca::enc {
namespace {

Eigen::Vector3d Centroid(const float* p, uint32_t n) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (uint32_t i = 0; i < n; ++i) c += Eigen::Vector3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  return c / double(n);
}

// The first frame less its centroid, once per fit (each frame's sums read
// it): the values Eigen::Vector3d(ref) - c0 gives, so the sums below are
// the same bits as forming that difference per vertex and frame.
std::vector<double> CentredReference(const float* ref, uint32_t n, const Eigen::Vector3d& c0) {
  std::vector<double> r(size_t(3) * n);
  for (uint32_t i = 0; i < n; ++i)
    for (uint32_t c = 0; c < 3; ++c) r[3 * i + c] = double(ref[3 * i + c]) - c0(c);
  return r;
}

// sum_i (p_i - ck)(r_i)^T over the vertices, entry (a, b) summed in vertex
// order as Eigen's `cross += u * r.transpose()` sums it; with `self`, also
// sum_i (p_i - ck)(p_i - ck)^T (symmetric: six sums, mirrored). Scalar
// accumulators instead of 3x3 Eigen temporaries per vertex: a quarter of the
// time of FitAlignment, which the map trial runs for every part.
void CentredSums(const float* p, const double* r, uint32_t n, const Eigen::Vector3d& ck, Eigen::Matrix3d* cross,
                 Eigen::Matrix3d* self) {
  const double cx = ck.x(), cy = ck.y(), cz = ck.z();
  double c00 = 0, c01 = 0, c02 = 0, c10 = 0, c11 = 0, c12 = 0, c20 = 0, c21 = 0, c22 = 0;
  double s00 = 0, s01 = 0, s02 = 0, s11 = 0, s12 = 0, s22 = 0;
  for (uint32_t i = 0; i < n; ++i) {
    const double u0 = double(p[3 * i]) - cx, u1 = double(p[3 * i + 1]) - cy, u2 = double(p[3 * i + 2]) - cz;
    const double r0 = r[3 * i], r1 = r[3 * i + 1], r2 = r[3 * i + 2];
    c00 += u0 * r0; c01 += u0 * r1; c02 += u0 * r2;
    c10 += u1 * r0; c11 += u1 * r1; c12 += u1 * r2;
    c20 += u2 * r0; c21 += u2 * r1; c22 += u2 * r2;
    if (self) {
      s00 += u0 * u0; s01 += u0 * u1; s02 += u0 * u2;
      s11 += u1 * u1; s12 += u1 * u2; s22 += u2 * u2;
    }
  }
  *cross << c00, c01, c02, c10, c11, c12, c20, c21, c22;
  if (self) *self << s00, s01, s02, s01, s11, s12, s02, s12, s22;
}

AffineMap Translation(const Eigen::Vector3d& t) {
  AffineMap m = IdentityMap();
  m[3] = t.x(); m[7] = t.y(); m[11] = t.z();
  return m;
}

}  // namespace

AffineMap IdentityMap() { return {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0}; }

bool InvertMap(const AffineMap& m, AffineMap* inverse) {
  Eigen::Matrix3d l;
  l << m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10];
  Eigen::Vector3d t(m[3], m[7], m[11]);
  Eigen::FullPivLU<Eigen::Matrix3d> lu(l);
  if (!lu.isInvertible()) return false;
  Eigen::Matrix3d li = lu.inverse();
  Eigen::Vector3d ti = -li * t;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) (*inverse)[size_t(4 * r + c)] = li(r, c);
    (*inverse)[size_t(4 * r + 3)] = ti(r);
  }
  return true;
}

void ApplyMap(const AffineMap& m, const float* in, uint32_t n, double* out) {
  for (uint32_t i = 0; i < n; ++i) {
    const double x = in[3 * i], y = in[3 * i + 1], z = in[3 * i + 2];
    for (int r = 0; r < 3; ++r)
      out[3 * i + uint32_t(r)] = m[size_t(4 * r)] * x + m[size_t(4 * r + 1)] * y + m[size_t(4 * r + 2)] * z + m[size_t(4 * r + 3)];
  }
}

std::vector<SimilarityParams> FitSimilarity(const Animation& a) {
  const uint32_t n = a.vertex_count;
  std::vector<SimilarityParams> params(a.frame_count);
  const float* ref = a.Frame(0);
  const Eigen::Vector3d c0 = Centroid(ref, n);
  double ref_energy = 0;
  for (uint32_t i = 0; i < n; ++i)
    ref_energy += (Eigen::Vector3d(ref[3 * i], ref[3 * i + 1], ref[3 * i + 2]) - c0).squaredNorm();
  const std::vector<double> r0 = CentredReference(ref, n, c0);
  for (uint32_t f = 0; f < a.frame_count; ++f) {
    const float* p = a.Frame(f);
    const Eigen::Vector3d ck = Centroid(p, n);
    Eigen::Matrix3d cross;
    CentredSums(p, r0.data(), n, ck, &cross, nullptr);
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Vector3d d(1, 1, (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1);
    const Eigen::Matrix3d r = svd.matrixU() * d.asDiagonal() * svd.matrixV().transpose();
    const double scale = ref_energy > 0 ? svd.singularValues().dot(d) / ref_energy : 1.0;
    const Eigen::AngleAxisd rotation(r);
    const Eigen::Vector3d v = rotation.angle() * rotation.axis();
    params[f] = {v.x(), v.y(), v.z(), ck.x(), ck.y(), ck.z(), std::log(scale > 1e-12 ? scale : 1.0)};
  }
  return params;
}

std::vector<AffineMap> FitAlignment(const Animation& a, int threads) {
  const uint32_t n = a.vertex_count;
  std::vector<AffineMap> maps(a.frame_count);
  const float* ref = a.Frame(0);
  const Eigen::Vector3d c0 = Centroid(ref, n);
  const std::vector<double> r0 = CentredReference(ref, n, c0);
  ParallelFor(a.frame_count, threads, [&](size_t frame) {
    const uint32_t f = uint32_t(frame);
    const float* p = a.Frame(f);
    const Eigen::Vector3d ck = Centroid(p, n);
    // Normal equations of  min_T sum |T (p_i - ck) - (r_i - c0)|^2 + mu |L - I|^2 ;
    // centring decouples the translation, and the small ridge towards the
    // identity keeps planar or collinear frames (cloth at rest) well posed.
    // rpt = sum r u^T is the transpose of CentredSums' sum u r^T.
    Eigen::Matrix3d ppt, upr;
    CentredSums(p, r0.data(), n, ck, &upr, &ppt);
    const Eigen::Matrix3d rpt = upr.transpose();
    const double mu = 1e-6 * ppt.trace() + 1e-300;
    Eigen::Matrix3d l = (rpt + mu * Eigen::Matrix3d::Identity()) *
                        (ppt + mu * Eigen::Matrix3d::Identity()).inverse();
    // Aligned frame = L (p - ck); the decoder's map is its inverse.
    AffineMap t = IdentityMap();
    Eigen::Vector3d tt = -l * ck;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) t[size_t(4 * r + c)] = l(r, c);
      t[size_t(4 * r + 3)] = tt(r);
    }
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(l);
    const auto& s = svd.singularValues();
    // 1e-2, not 1e-3: a planar mesh with one vertex leaving the plane once
    // fitted a map of condition 400, whose inverse (the decoder's) scaled
    // every quantization error by that much (fuzz regression roundtrip/crash-8a7f…).
    const bool well_conditioned = std::isfinite(s(0)) && s(2) > 1e-2 * s(0) && l.determinant() > 0;
    if (!well_conditioned || !InvertMap(t, &maps[f])) maps[f] = Translation(ck);
  });
  return maps;
}

}  // namespace mpca::enc
