// Per-point labels of pwclo_synth's sequences (ROOT/sequences/NN/labels/NNNNNN.label): one uint32
// per point of the scan, in the scan's order: 0 static, 1 ground, 100 + k moving object k.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace pcl_pwclo {

/// Per-point labels written to labels/NNNNNN.label (uint32).
enum Label : std::uint32_t {
  kLabelStatic = 0,        ///< static scenery (buildings, poles, vegetation, parked cars...)
  kLabelGround = 1,        ///< road, sidewalk, curb, terrain
  kLabelMovingFirst = 100  ///< moving object k has label 100 + k, the same in every frame
};

/// Writes the labels of one scan (little-endian uint32, atomically: a temporary file renamed).
void writeLabels(const std::string& path, const std::vector<std::uint32_t>& labels);
/// Reads the labels of one scan. Throws pcl_pwclo::Error naming the path when the file is missing,
/// its size is not a multiple of 4, or (expected_count > 0) it does not hold one label per point.
std::vector<std::uint32_t> readLabels(const std::string& path, std::size_t expected_count = 0);
/// ROOT/sequences/NN/labels/%06d.label.
std::string labelPath(const std::string& root, const std::string& sequence, std::size_t frame);
/// A point on a moving object (the embedding mask should give it a low weight, paper Fig. 7).
inline bool isMovingLabel(std::uint32_t label) {
  return label >= kLabelMovingFirst;
}

}  // namespace pcl_pwclo
