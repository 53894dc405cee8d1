// Point operations (Sec. 3.2 of the paper; docs/spec/network-spec.md §1.6): FPS as in the
// PointNet++ kernel (start at index 0), kNN with a KD-tree per cloud (nanoflann; exact, ties by lower index,
// O(N K) memory), gather/group.
#include "nn/ops.h"

#include <ATen/Parallel.h>
#include <nanoflann.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "pcl_pwclo/util/error.h"

namespace pcl_pwclo::nn {
namespace {

torch::Tensor hostFloat(const torch::Tensor& t, const char* what) {
  if (t.dim() != 3 || t.size(2) != 3) throw Error(std::string(what) + " must be [B, N, 3], got " + c10::str(t.sizes()));
  return t.detach().to(torch::kCPU, torch::kFloat).contiguous();
}

inline float dist2(const float* a, const float* b) {
  const float dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
  return dx * dx + dy * dy + dz * dz;
}

// One cloud for nanoflann's KD-tree (float xyz, row-major [N, 3]).
struct CloudAdaptor {
  const float* pts;
  std::size_t n;
  std::size_t kdtree_get_point_count() const { return n; }
  float kdtree_get_pt(std::size_t i, std::size_t axis) const { return pts[3 * i + axis]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

// The k best (distance, index) pairs in the exact order of the brute-force reference: ascending
// distance, ties to the lower index. nanoflann's own result set keeps the first of equal
// distances it meets and admits only points strictly closer than its worst, so it can lose a tie
// by index; this one keeps the order and reports a slightly larger worst distance (one part in
// 1e5), so that nanoflann visits every leaf that may hold an equal distance despite rounding in
// its incremental box bounds.
class OrderedKnnResult {
 public:
  OrderedKnnResult(std::vector<std::pair<float, std::uint32_t>>& best, std::size_t k) : best_(best), k_(k) {
    best_.clear();
  }
  bool full() const { return best_.size() == k_; }
  float worstDist() const {
    return full() ? best_.back().first * 1.00001f + std::numeric_limits<float>::denorm_min()
                  : std::numeric_limits<float>::infinity();
  }
  bool addPoint(float d, std::uint32_t i) {
    const std::pair<float, std::uint32_t> c{d, i};
    if (!full()) {
      best_.insert(std::upper_bound(best_.begin(), best_.end(), c), c);
    } else if (c < best_.back()) {
      best_.pop_back();
      best_.insert(std::upper_bound(best_.begin(), best_.end(), c), c);
    }
    return true;  // never stop early: a later leaf may still win a tie
  }

 private:
  std::vector<std::pair<float, std::uint32_t>>& best_;
  std::size_t k_;
};

// A KD-tree over one cloud (nanoflann; leaves of up to 16 points). Against the hand-written tree
// it replaced (9fa3b7c), side by side in one run at 1 thread on the 2-core development machine,
// medians of 7, identical indices: 2048 queries in 8192 points k 32 9.09 / 8.35 ms; 512 in 2048 k 32
// 1.66 / 1.77; 2048 in 2048 k 6 1.54 / 1.79, k 4 1.22 / 1.47; 8192 in 2048 k 8 8.36 / 7.64 (0.83-1.09x,
// 1.04x in sum), so the library stays. Its squared distance is
// dx*dx + dy*dy + dz*dz in float, in that order (nanoflann::L2_Simple_Adaptor), as the reference.
class KdTree {
 public:
  KdTree(const float* pts, int n)
      : cloud_{pts, std::size_t(n)}, index_(3, cloud_, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}  // builds

  // The k best (distance, index) pairs, sorted ascending, written to out_idx / out_d.
  void query(const float* q, int k, int64_t* out_idx, float* out_d) const {
    thread_local std::vector<std::pair<float, std::uint32_t>> best;
    OrderedKnnResult result(best, std::size_t(k));
    index_.findNeighbors(result, q, nanoflann::SearchParams());
    for (int j = 0; j < k; ++j) {
      out_idx[j] = best[j].second;
      out_d[j] = best[j].first;
    }
  }

 private:
  using Index =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor, float, std::uint32_t>,
                                          CloudAdaptor, 3, std::uint32_t>;
  CloudAdaptor cloud_;
  Index index_;
};

// The O(N M) kernel: every pick updates every point's distance to the picked set.
void fpsDense(const float* pb, int64_t N, int64_t npoint, int64_t* o) {
  // Structure of arrays, padded to a multiple of 8 lanes (padding never wins: distance -1).
  const int64_t Np = (N + 7) / 8 * 8;
  std::vector<float> X(Np), Y(Np), Z(Np), mind(Np);
  for (int64_t i = 0; i < N; ++i) X[i] = pb[3 * i], Y[i] = pb[3 * i + 1], Z[i] = pb[3 * i + 2];
  std::fill(mind.begin(), mind.begin() + N, 1e10f);
  std::fill(mind.begin() + N, mind.end(), -1.f);
  int64_t last = 0;
  o[0] = 0;
  for (int64_t m = 1; m < npoint; ++m) {
    const float cx = X[last], cy = Y[last], cz = Z[last];
    float* md = mind.data();
    for (int64_t i = 0; i < N; ++i) {  // vectorisable: the same arithmetic as dist2
      const float dx = X[i] - cx, dy = Y[i] - cy, dz = Z[i] - cz;
      md[i] = std::min(md[i], dx * dx + dy * dy + dz * dz);
    }
    // argmax, first index on ties: per-lane first maxima, then the lowest index among equals.
    float lv[8];
    int32_t li[8];
    for (int l = 0; l < 8; ++l) lv[l] = -2.f, li[l] = 0;
    for (int64_t i = 0; i < Np; i += 8)
      for (int l = 0; l < 8; ++l) {
        const float d = md[i + l];
        const bool better = d > lv[l];
        lv[l] = better ? d : lv[l];
        li[l] = better ? static_cast<int32_t>(i + l) : li[l];
      }
    int best = 0;
    for (int l = 1; l < 8; ++l)
      if (lv[l] > lv[best] || (lv[l] == lv[best] && li[l] < li[best])) best = l;
    last = li[best];
    o[m] = last;
  }
}

// The same picks with the points in spatial buckets (a k-d split into boxes of at most
// kBucket points): a pick can lower a point's distance to the picked set only if it is nearer
// than that distance, so a bucket whose box is farther from the pick than its largest
// distance is left as it is. Each bucket keeps its largest distance and the lowest index that has
// it; the pick is the largest over the buckets, ties to the lower index, as in fpsDense.
class BucketedFps {
 public:
  static constexpr int64_t kBucket = 64;

  BucketedFps(const float* pb, int64_t n) {
    std::vector<int32_t> order(n);
    for (int64_t i = 0; i < n; ++i) order[i] = static_cast<int32_t>(i);
    split(pb, order.data(), order.data(), order.data() + n);
    begin_.push_back(static_cast<int32_t>(n));  // the end of the last bucket
    // Within a bucket the points go in index order, so its first maximum is its lowest index.
    X_.resize(n), Y_.resize(n), Z_.resize(n), mind_.resize(n), idx_.resize(n);
    for (std::size_t b = 0; b + 1 < begin_.size(); ++b) {
      const int64_t b0 = begin_[b], b1 = begin_[b + 1];
      std::sort(order.begin() + b0, order.begin() + b1);
      Box box;
      for (int64_t i = b0; i < b1; ++i) {
        const float* q = pb + 3 * order[i];
        X_[i] = q[0], Y_[i] = q[1], Z_[i] = q[2], idx_[i] = order[i];
        for (int a = 0; a < 3; ++a) box.lo[a] = std::min(box.lo[a], q[a]), box.hi[a] = std::max(box.hi[a], q[a]);
      }
      boxes_.push_back(box);
    }
    pos_.resize(n);
    for (int64_t i = 0; i < n; ++i) pos_[idx_[i]] = static_cast<int32_t>(i);
  }

  void run(int64_t npoint, int64_t* o) {
    std::fill(mind_.begin(), mind_.end(), 1e10f);
    const std::size_t nb = begin_.size() - 1;
    bmax_.assign(nb, 1e10f);
    barg_.resize(nb);
    for (std::size_t b = 0; b < nb; ++b) barg_[b] = idx_[begin_[b]];
    int64_t last = 0;
    o[0] = 0;
    for (int64_t m = 1; m < npoint; ++m) {
      const int32_t p = pos_[last];
      const float cx = X_[p], cy = Y_[p], cz = Z_[p];
      for (std::size_t b = 0; b < nb; ++b) {
        // A bound below every point's squared distance to the pick; the margin of 1e-5 keeps
        // float rounding from skipping a bucket that the dense kernel would change.
        const Box& x = boxes_[b];
        const float ex = std::max({0.f, x.lo[0] - cx, cx - x.hi[0]});
        const float ey = std::max({0.f, x.lo[1] - cy, cy - x.hi[1]});
        const float ez = std::max({0.f, x.lo[2] - cz, cz - x.hi[2]});
        if ((ex * ex + ey * ey + ez * ez) * (1.f - 1e-5f) > bmax_[b]) continue;
        update(b, cx, cy, cz);
      }
      std::size_t best = 0;
      for (std::size_t b = 1; b < nb; ++b)
        if (bmax_[b] > bmax_[best] || (bmax_[b] == bmax_[best] && barg_[b] < barg_[best])) best = b;
      last = barg_[best];
      o[m] = last;
    }
  }

 private:
  struct Box {
    float lo[3] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                   std::numeric_limits<float>::infinity()};
    float hi[3] = {-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                   -std::numeric_limits<float>::infinity()};
  };

  // Median split on the widest axis until a part has at most kBucket points.
  void split(const float* pb, int32_t* base, int32_t* first, int32_t* last) {
    const int64_t count = last - first;
    if (count <= kBucket) {
      begin_.push_back(static_cast<int32_t>(first - base));
      return;
    }
    float lo[3], hi[3];
    for (int a = 0; a < 3; ++a) lo[a] = hi[a] = pb[3 * first[0] + a];
    for (const int32_t* i = first; i != last; ++i)
      for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], pb[3 * *i + a]), hi[a] = std::max(hi[a], pb[3 * *i + a]);
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
    int32_t* mid = first + count / 2;
    std::nth_element(first, mid, last, [&](int32_t u, int32_t v) { return pb[3 * u + axis] < pb[3 * v + axis]; });
    split(pb, base, first, mid);
    split(pb, base, mid, last);
  }

  void update(std::size_t b, float cx, float cy, float cz) {
    const int64_t b0 = begin_[b], b1 = begin_[b + 1];
    float* md = mind_.data();
    for (int64_t i = b0; i < b1; ++i) {  // the same arithmetic as fpsDense
      const float dx = X_[i] - cx, dy = Y_[i] - cy, dz = Z_[i] - cz;
      md[i] = std::min(md[i], dx * dx + dy * dy + dz * dz);
    }
    int64_t arg = b0;
    for (int64_t i = b0 + 1; i < b1; ++i)
      if (md[i] > md[arg]) arg = i;
    bmax_[b] = md[arg];
    barg_[b] = idx_[arg];
  }

  std::vector<int32_t> begin_;  ///< each bucket's first slot, then the end (n)
  std::vector<Box> boxes_;
  std::vector<float> X_, Y_, Z_, mind_, bmax_;
  std::vector<int32_t> idx_, pos_, barg_;  ///< slot -> point, point -> slot, bucket -> its argmax point
};

}  // namespace

namespace {
// Both entry points: checks, then `dense` or the choice by size, per batch element.
torch::Tensor sampleFarthest(const torch::Tensor& xyz_in, int64_t npoint, bool dense, const std::string& what) {
  const auto xyz = hostFloat(xyz_in, (what + ": xyz").c_str());
  const int64_t B = xyz.size(0), N = xyz.size(1);
  if (npoint < 1 || npoint > N)
    throw Error(what + ": npoint = " + std::to_string(npoint) + " must be in [1, " + std::to_string(N) + "]");
  auto out = torch::empty({B, npoint}, torch::kLong);
  const float* p = xyz.data_ptr<float>();
  int64_t* o = out.data_ptr<int64_t>();
  at::parallel_for(0, B, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) {
      if (!dense && N >= kFpsBucketedFrom)
        BucketedFps(p + b * N * 3, N).run(npoint, o + b * npoint);
      else
        fpsDense(p + b * N * 3, N, npoint, o + b * npoint);
    }
  });
  return out.to(xyz_in.device());
}
}  // namespace

torch::Tensor farthestPointSample(const torch::Tensor& xyz, int64_t npoint) {
  return sampleFarthest(xyz, npoint, false, "farthestPointSample");
}

torch::Tensor farthestPointSampleDense(const torch::Tensor& xyz, int64_t npoint) {
  return sampleFarthest(xyz, npoint, true, "farthestPointSampleDense");
}

torch::Tensor knn(const torch::Tensor& query_in, const torch::Tensor& reference_in, int64_t k,
                  torch::Tensor* dist2_out) {
  const auto query = hostFloat(query_in, "knn: query");
  const auto ref = hostFloat(reference_in, "knn: reference");
  const int64_t B = query.size(0), M = query.size(1), N = ref.size(1);
  if (ref.size(0) != B) throw Error("knn: query and reference batch sizes differ");
  if (k < 1 || k > N)
    throw Error("knn: k = " + std::to_string(k) + " must be in [1, " + std::to_string(N) + "] (the reference points)");
  auto idx = torch::empty({B, M, k}, torch::kLong);
  auto dd = torch::empty({B, M, k}, torch::kFloat);
  const float* q = query.data_ptr<float>();
  const float* r = ref.data_ptr<float>();
  std::vector<std::unique_ptr<KdTree>> trees(B);
  at::parallel_for(0, B, 1, [&](int64_t b0, int64_t b1) {
    for (int64_t b = b0; b < b1; ++b) trees[b] = std::make_unique<KdTree>(r + b * N * 3, static_cast<int>(N));
  });
  int64_t* oi = idx.data_ptr<int64_t>();
  float* od = dd.data_ptr<float>();
  at::parallel_for(0, B * M, 64, [&](int64_t i0, int64_t i1) {
    for (int64_t i = i0; i < i1; ++i) trees[i / M]->query(q + 3 * i, static_cast<int>(k), oi + i * k, od + i * k);
  });
  if (dist2_out) *dist2_out = dd.to(query_in.device());
  return idx.to(query_in.device());
}

torch::Tensor gatherPoints(const torch::Tensor& points, const torch::Tensor& idx) {
  const int64_t B = points.size(0), N = points.size(1), C = points.size(2), M = idx.size(1);
  auto offset = (torch::arange(B, idx.options()) * N).view({B, 1});
  auto flat = (idx + offset).reshape({-1});
  return points.reshape({B * N, C}).index_select(0, flat).view({B, M, C});
}

torch::Tensor groupPoints(const torch::Tensor& points, const torch::Tensor& idx) {
  const int64_t B = points.size(0), N = points.size(1), C = points.size(2), M = idx.size(1), K = idx.size(2);
  auto offset = (torch::arange(B, idx.options()) * N).view({B, 1, 1});
  auto flat = (idx + offset).reshape({-1});
  return points.reshape({B * N, C}).index_select(0, flat).view({B, M, K, C});
}

}  // namespace pcl_pwclo::nn
