#include "pcl_pwclo/geometric/kd_tree.h"

#include <nanoflann.hpp>

#include <cmath>
#include <limits>

namespace pcl_pwclo::geometric {
namespace {

struct CloudAdaptor {
  const Points* pts;
  std::size_t kdtree_get_point_count() const { return std::size_t(pts->rows()); }
  float kdtree_get_pt(std::size_t i, std::size_t axis) const { return (*pts)(Eigen::Index(i), Eigen::Index(axis)); }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

}  // namespace

struct KdTree::Index {
  using Tree =
      nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, CloudAdaptor, float, std::uint32_t>,
                                          CloudAdaptor, 3, std::uint32_t>;
  Points pts;
  CloudAdaptor cloud{&pts};
  Tree tree;
  // nanoflann 1.4's constructor builds the index.
  explicit Index(Points p) : pts(std::move(p)), tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {}
};

KdTree::KdTree(Points points) : index_(std::make_unique<Index>(std::move(points))) {}
KdTree::~KdTree() = default;
KdTree::KdTree(KdTree&&) noexcept = default;
KdTree& KdTree::operator=(KdTree&&) noexcept = default;
const Points& KdTree::points() const {
  return index_->pts;
}

int KdTree::nearest(const float* q, float max_distance, float& d2) const {
  if (size() == 0) return -1;
  std::uint32_t i = 0;
  nanoflann::KNNResultSet<float, std::uint32_t> result(1);
  result.init(&i, &d2);
  // The bound as the initial worst distance prunes every branch beyond it (nanoflann adds a
  // point only when it is nearer than the worst distance).
  const float bound = max_distance * max_distance;
  if (std::isfinite(bound)) d2 = std::nextafter(bound, std::numeric_limits<float>::infinity());
  index_->tree.findNeighbors(result, q, nanoflann::SearchParams());
  if (result.size() == 0 || d2 > bound) return -1;
  return int(i);
}

void KdTree::knn(const float* q, int k, std::vector<std::uint32_t>& index, std::vector<float>& d2,
                 float epsilon) const {
  const std::size_t n = std::min<std::size_t>(std::size_t(std::max(k, 0)), size());
  index.resize(n);
  d2.resize(n);
  if (n == 0) return;
  nanoflann::KNNResultSet<float, std::uint32_t> result(n);
  result.init(index.data(), d2.data());
  index_->tree.findNeighbors(result, q, nanoflann::SearchParams(32, epsilon));
  index.resize(result.size());
  d2.resize(result.size());
}

}  // namespace pcl_pwclo::geometric
