// The devkit's segment error (pcl_pwclo/metrics/devkit.h says what is double and what is
// float). Each operation is written out in the devkit's order, so that every rounding is the
// devkit's: test/data/metrics/make_devkit_golden.py computes the same numbers independently.
#include "pcl_pwclo/metrics/devkit.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "pcl_pwclo/util/error.h"

// No fused multiply-add: a * b + c must round twice, as the devkit's (baseline x86-64) build and
// the Python reference do. GCC contracts across statements when FMA is enabled (-march=native).
#if defined(__clang__)
#pragma clang fp contract(off)
#elif defined(__GNUC__)
#pragma GCC optimize("fp-contract=off")
#endif

namespace pcl_pwclo {

SE3 devkitInverse(const SE3& M) {
  constexpr int n = 4;
  SE3 A = M;                      // reduced to the identity (its other columns are not needed)
  SE3 B = SE3::Identity();        // the right-hand side: becomes inv(M)
  int reduced[n] = {0, 0, 0, 0};  // per index: 1 once that column (and row) holds a pivot
  for (int step = 0; step < n; ++step) {
    // Full pivoting: the largest |A(j,k)| over the rows and columns without a pivot; ">=" keeps
    // the last of equal candidates in row-major order.
    double big = 0.0;
    int prow = -1, pcol = -1;
    for (int j = 0; j < n; ++j) {
      if (reduced[j] == 1) continue;
      for (int k = 0; k < n; ++k) {
        if (reduced[k] == 0 && std::abs(A(j, k)) >= big) {
          big = std::abs(A(j, k));
          prow = j;
          pcol = k;
        }
      }
    }
    if (pcol < 0) throw Error("devkit inverse: a NaN in the matrix; the poses must be finite");
    ++reduced[pcol];
    if (prow != pcol) {  // bring the pivot onto the diagonal by a row swap
      A.row(prow).swap(A.row(pcol));
      B.row(prow).swap(B.row(pcol));
    }
    if (std::abs(A(pcol, pcol)) < 1e-20) {
      throw Error("devkit inverse: singular pose matrix (pivot below 1e-20); check the pose file");
    }
    // Scale the pivot row by the reciprocal. In A the pivot entry is set to 1 first, so that the
    // stored value is 1/pivot (the devkit builds the inverse in place there too; only B is used).
    const double inv_pivot = 1.0 / A(pcol, pcol);
    A(pcol, pcol) = 1.0;
    for (int l = 0; l < n; ++l) A(pcol, l) *= inv_pivot;
    for (int l = 0; l < n; ++l) B(pcol, l) *= inv_pivot;
    // Reduce every other row by its entry in the pivot column.
    for (int r = 0; r < n; ++r) {
      if (r == pcol) continue;
      const double factor = A(r, pcol);
      A(r, pcol) = 0.0;
      for (int l = 0; l < n; ++l) A(r, l) -= A(pcol, l) * factor;
      for (int l = 0; l < n; ++l) B(r, l) -= B(pcol, l) * factor;
    }
  }
  return B;
}

SE3 devkitProduct(const SE3& A, const SE3& B) {
  SE3 C = SE3::Zero();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      for (int k = 0; k < 4; ++k) C(i, j) += A(i, k) * B(k, j);
  return C;
}

SegmentError devkitSegmentError(const SE3& gt_first, const SE3& gt_last, const SE3& result_first,
                                const SE3& result_last) {
  const SE3 dG = devkitProduct(devkitInverse(gt_first), gt_last);
  const SE3 dP = devkitProduct(devkitInverse(result_first), result_last);
  const SE3 E = devkitProduct(devkitInverse(dP), dG);

  // rotationError(): float a, b, c; d = 0.5 * (a + b + c - 1.0) with the float sum a + b + c
  // widened to double for "- 1.0" and "0.5 *", then rounded to float; acos of the clamped float.
  const float a = static_cast<float>(E(0, 0));
  const float b = static_cast<float>(E(1, 1));
  const float c = static_cast<float>(E(2, 2));
  const float trace = (a + b) + c;
  const float d = static_cast<float>(0.5 * (static_cast<double>(trace) - 1.0));
  // translationError(): float dx, dy, dz; float squares, sums and sqrt.
  const float dx = static_cast<float>(E(0, 3));
  const float dy = static_cast<float>(E(1, 3));
  const float dz = static_cast<float>(E(2, 3));
  const float sum_sq = (dx * dx + dy * dy) + dz * dz;

  SegmentError e;
  e.r_rad = std::acos(std::max(std::min(d, 1.0f), -1.0f));  // the float overload: acosf
  e.t_m = std::sqrt(sum_sq);                                // the float overload: sqrtf
  return e;
}

}  // namespace pcl_pwclo
