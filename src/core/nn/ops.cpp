// Point operations (Sec. 3.2 of the paper; docs/spec/network-spec.md §1.6): FPS as in the
// PointNet++ kernel (start at index 0), kNN with a KD-tree per cloud (exact, ties by lower index,
// O(N K) memory), gather/group.
#include "pcl_pwclo/nn/ops.h"

#include <ATen/Parallel.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "pcl_pwclo/core/error.h"

namespace pwclo::nn {
namespace {

torch::Tensor hostFloat(const torch::Tensor& t, const char* what) {
  if (t.dim() != 3 || t.size(2) != 3)
    throw Error(std::string(what) + " must be [B, N, 3], got " + c10::str(t.sizes()));
  return t.detach().to(torch::kCPU, torch::kFloat).contiguous();
}

inline float dist2(const float* a, const float* b) {
  const float dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
  return dx * dx + dy * dy + dz * dz;
}

// A KD-tree over one cloud: median splits on the widest axis, leaves of up to 16 points.
class KdTree {
 public:
  KdTree(const float* pts, int n) : pts_(pts), perm_(n) {
    for (int i = 0; i < n; ++i) perm_[i] = i;
    nodes_.reserve(2 * (n / 4 + 1));
    build(0, n);
  }

  // The k best (distance, index) pairs, sorted ascending, written to out_idx / out_d.
  void query(const float* q, int k, int64_t* out_idx, float* out_d) const {
    std::vector<std::pair<float, int>>& best = scratch();
    best.clear();
    search(0, q, k, best);
    for (int j = 0; j < k; ++j) {
      out_idx[j] = best[j].second;
      out_d[j] = best[j].first;
    }
  }

 private:
  struct Node {
    float lo[3], hi[3];
    int begin, end, left, right;
  };

  static std::vector<std::pair<float, int>>& scratch() {
    thread_local std::vector<std::pair<float, int>> s;
    return s;
  }

  int build(int begin, int end) {
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(Node{});
    Node node;
    for (int a = 0; a < 3; ++a) {
      node.lo[a] = std::numeric_limits<float>::infinity();
      node.hi[a] = -std::numeric_limits<float>::infinity();
    }
    for (int i = begin; i < end; ++i)
      for (int a = 0; a < 3; ++a) {
        node.lo[a] = std::min(node.lo[a], pts_[3 * perm_[i] + a]);
        node.hi[a] = std::max(node.hi[a], pts_[3 * perm_[i] + a]);
      }
    node.begin = begin;
    node.end = end;
    node.left = node.right = -1;
    if (end - begin > 16) {
      int axis = 0;
      for (int a = 1; a < 3; ++a)
        if (node.hi[a] - node.lo[a] > node.hi[axis] - node.lo[axis]) axis = a;
      const int mid = (begin + end) / 2;
      std::nth_element(perm_.begin() + begin, perm_.begin() + mid, perm_.begin() + end,
                       [&](int x, int y) { return pts_[3 * x + axis] < pts_[3 * y + axis]; });
      node.left = build(begin, mid);
      node.right = build(mid, end);
    }
    nodes_[id] = node;
    return id;
  }

  // Lower bound of the float distance of any point in the box (monotone rounding: exact bound).
  static float boxDist2(const Node& n, const float* q) {
    float s = 0.f;
    float g[3];
    for (int a = 0; a < 3; ++a) g[a] = q[a] < n.lo[a] ? n.lo[a] - q[a] : (q[a] > n.hi[a] ? q[a] - n.hi[a] : 0.f);
    s = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
    return s;
  }

  void search(int id, const float* q, int k, std::vector<std::pair<float, int>>& best) const {
    const Node& n = nodes_[id];
    if (n.left < 0) {
      for (int i = n.begin; i < n.end; ++i) {
        const int p = perm_[i];
        const std::pair<float, int> c{dist2(q, pts_ + 3 * p), p};
        if (static_cast<int>(best.size()) < k) {
          best.insert(std::upper_bound(best.begin(), best.end(), c), c);
        } else if (c < best.back()) {
          best.pop_back();
          best.insert(std::upper_bound(best.begin(), best.end(), c), c);
        }
      }
      return;
    }
    const float dl = boxDist2(nodes_[n.left], q), dr = boxDist2(nodes_[n.right], q);
    const int first = dl <= dr ? n.left : n.right, second = dl <= dr ? n.right : n.left;
    const float d1 = std::min(dl, dr), d2 = std::max(dl, dr);
    // Prune only when strictly farther: an equal distance may still win a tie by index.
    if (static_cast<int>(best.size()) < k || d1 <= best.back().first) search(first, q, k, best);
    if (static_cast<int>(best.size()) < k || d2 <= best.back().first) search(second, q, k, best);
  }

  const float* pts_;
  std::vector<int> perm_;
  std::vector<Node> nodes_;
};

}  // namespace

torch::Tensor farthestPointSample(const torch::Tensor& xyz_in, int64_t npoint) {
  const auto xyz = hostFloat(xyz_in, "farthestPointSample: xyz");
  const int64_t B = xyz.size(0), N = xyz.size(1);
  if (npoint < 1 || npoint > N)
    throw Error("farthestPointSample: npoint = " + std::to_string(npoint) + " must be in [1, " + std::to_string(N) + "]");
  auto out = torch::empty({B, npoint}, torch::kLong);
  const float* p = xyz.data_ptr<float>();
  int64_t* o = out.data_ptr<int64_t>();
  at::parallel_for(0, B, 1, [&](int64_t b0, int64_t b1) {
    // Structure of arrays, padded to a multiple of 8 lanes (padding never wins: distance -1).
    const int64_t Np = (N + 7) / 8 * 8;
    std::vector<float> X(Np), Y(Np), Z(Np), mind(Np);
    for (int64_t b = b0; b < b1; ++b) {
      const float* pb = p + b * N * 3;
      for (int64_t i = 0; i < N; ++i) X[i] = pb[3 * i], Y[i] = pb[3 * i + 1], Z[i] = pb[3 * i + 2];
      std::fill(mind.begin(), mind.begin() + N, 1e10f);
      std::fill(mind.begin() + N, mind.end(), -1.f);
      int64_t last = 0;
      o[b * npoint] = 0;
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
        o[b * npoint + m] = last;
      }
    }
  });
  return out.to(xyz_in.device());
}

torch::Tensor knn(const torch::Tensor& query_in, const torch::Tensor& reference_in, int64_t k, torch::Tensor* dist2_out) {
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

namespace {
bool fusable(std::initializer_list<const torch::Tensor*> ts) {
  if (torch::GradMode::is_enabled()) return false;
  for (const auto* t : ts)
    if (t->defined() && (!t->device().is_cpu() || t->scalar_type() != torch::kFloat)) return false;
  return true;
}
}  // namespace

torch::Tensor gatherAddRelu(const torch::Tensor& source_in, const torch::Tensor& idx_in, const torch::Tensor& centre_in,
                            const torch::Tensor& pair_in) {
  if (!fusable({&source_in, &centre_in, &pair_in}) || !idx_in.device().is_cpu()) {
    auto y = centre_in.unsqueeze(2) + groupPoints(source_in, idx_in);
    if (pair_in.defined()) y = y + pair_in;
    return torch::relu(y);
  }
  const auto source = source_in.contiguous(), idx = idx_in.contiguous(), centre = centre_in.contiguous();
  const auto pair = pair_in.defined() ? pair_in.contiguous() : pair_in;
  const int64_t B = idx.size(0), M = idx.size(1), K = idx.size(2), N = source.size(1), C = source.size(2);
  const bool shared_centre = centre.size(0) == 1 && centre.size(1) == 1 && M * B > 1;
  auto out = torch::empty({B, M, K, C}, source.options());
  const float* src = source.data_ptr<float>();
  const float* ctr = centre.data_ptr<float>();
  const float* pr = pair.defined() ? pair.data_ptr<float>() : nullptr;
  const int64_t* ix = idx.data_ptr<int64_t>();
  float* o = out.data_ptr<float>();
  at::parallel_for(0, B * M, 16, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t b = r / M;
      const float* c = shared_centre ? ctr : ctr + r * C;
      for (int64_t k = 0; k < K; ++k) {
        const int64_t pk = r * K + k;
        const float* s = src + (b * N + ix[pk]) * C;
        float* d = o + pk * C;
        if (pr) {
          const float* p = pr + pk * C;
          for (int64_t j = 0; j < C; ++j) d[j] = std::max(0.f, s[j] + c[j] + p[j]);
        } else {
          for (int64_t j = 0; j < C; ++j) d[j] = std::max(0.f, c[j] + s[j]);
        }
      }
    }
  });
  return out;
}

torch::Tensor maxOverNeighbours(const torch::Tensor& x_in) {
  if (!fusable({&x_in})) return std::get<0>(x_in.max(2));
  const auto x = x_in.contiguous();
  const int64_t B = x.size(0), M = x.size(1), K = x.size(2), C = x.size(3);
  auto out = torch::empty({B, M, C}, x.options());
  const float* p = x.data_ptr<float>();
  float* o = out.data_ptr<float>();
  at::parallel_for(0, B * M, 16, [&](int64_t r0, int64_t r1) {
    for (int64_t r = r0; r < r1; ++r) {
      float* d = o + r * C;
      const float* s = p + r * K * C;
      for (int64_t j = 0; j < C; ++j) d[j] = s[j];
      for (int64_t k = 1; k < K; ++k)
        for (int64_t j = 0; j < C; ++j) d[j] = std::max(d[j], s[k * C + j]);
    }
  });
  return out;
}

torch::Tensor attentionPool(const torch::Tensor& logits_in, const torch::Tensor& values_in, const torch::Tensor& idx_in) {
  if (!fusable({&logits_in, &values_in}) || (idx_in.defined() && !idx_in.device().is_cpu())) {
    const auto v = idx_in.defined() ? groupPoints(values_in, idx_in) : values_in;
    return (torch::softmax(logits_in, 2) * v).sum(2);
  }
  const auto logits = logits_in.contiguous(), values = values_in.contiguous();
  const auto idx = idx_in.defined() ? idx_in.contiguous() : idx_in;
  const int64_t B = logits.size(0), M = logits.size(1), K = logits.size(2), C = logits.size(3);
  const int64_t N = idx.defined() ? values.size(1) : 0;
  auto out = torch::empty({B, M, C}, logits.options());
  const float* lg = logits.data_ptr<float>();
  const float* vv = values.data_ptr<float>();
  const int64_t* ix = idx.defined() ? idx.data_ptr<int64_t>() : nullptr;
  float* o = out.data_ptr<float>();
  at::parallel_for(0, B * M, 16, [&](int64_t r0, int64_t r1) {
    std::vector<float> mx(C), den(C), num(C);
    for (int64_t r = r0; r < r1; ++r) {
      const int64_t b = r / M;
      const float* l = lg + r * K * C;
      for (int64_t j = 0; j < C; ++j) mx[j] = l[j];
      for (int64_t k = 1; k < K; ++k)
        for (int64_t j = 0; j < C; ++j) mx[j] = std::max(mx[j], l[k * C + j]);
      std::fill(den.begin(), den.end(), 0.f);
      std::fill(num.begin(), num.end(), 0.f);
      for (int64_t k = 0; k < K; ++k) {
        const float* v = ix ? vv + (b * N + ix[r * K + k]) * C : vv + (r * K + k) * C;
        for (int64_t j = 0; j < C; ++j) {
          const float e = std::exp(l[k * C + j] - mx[j]);
          den[j] += e;
          num[j] += e * v[j];
        }
      }
      for (int64_t j = 0; j < C; ++j) o[r * C + j] = num[j] / den[j];
    }
  });
  return out;
}

torch::Tensor farthestPointSampleBruteForce(const torch::Tensor& xyz_in, int64_t npoint) {
  const auto xyz = hostFloat(xyz_in, "xyz");
  const int64_t B = xyz.size(0), N = xyz.size(1);
  auto out = torch::empty({B, npoint}, torch::kLong);
  for (int64_t b = 0; b < B; ++b) {
    const float* pb = xyz.data_ptr<float>() + b * N * 3;
    std::vector<float> D(N * N);  // the full matrix: the naive reference
    for (int64_t i = 0; i < N; ++i)
      for (int64_t j = 0; j < N; ++j) D[i * N + j] = dist2(pb + 3 * i, pb + 3 * j);
    std::vector<int64_t> picked{0};
    while (static_cast<int64_t>(picked.size()) < npoint) {
      float bestd = -1.f;
      int64_t besti = 0;
      for (int64_t j = 0; j < N; ++j) {
        float d = 1e10f;
        for (int64_t s : picked) d = std::min(d, D[s * N + j]);
        if (d > bestd) bestd = d, besti = j;
      }
      picked.push_back(besti);
    }
    for (int64_t m = 0; m < npoint; ++m) out[b][m] = picked[m];
  }
  return out;
}

torch::Tensor knnBruteForce(const torch::Tensor& query_in, const torch::Tensor& reference_in, int64_t k, torch::Tensor* dist2_out) {
  const auto query = hostFloat(query_in, "query");
  const auto ref = hostFloat(reference_in, "reference");
  const int64_t B = query.size(0), M = query.size(1), N = ref.size(1);
  auto idx = torch::empty({B, M, k}, torch::kLong);
  auto dd = torch::empty({B, M, k}, torch::kFloat);
  for (int64_t b = 0; b < B; ++b)
    for (int64_t m = 0; m < M; ++m) {
      const float* q = query.data_ptr<float>() + (b * M + m) * 3;
      std::vector<std::pair<float, int64_t>> all(N);
      for (int64_t j = 0; j < N; ++j) all[j] = {dist2(q, ref.data_ptr<float>() + (b * N + j) * 3), j};
      std::sort(all.begin(), all.end());
      for (int64_t j = 0; j < k; ++j) {
        idx[b][m][j] = all[j].second;
        dd[b][m][j] = all[j].first;
      }
    }
  if (dist2_out) *dist2_out = dd;
  return idx;
}

}  // namespace pwclo::nn
