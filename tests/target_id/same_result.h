// Two identifications of one frame that must agree exactly (a model and its
// saved-and-loaded copy: the file keeps every feature and threshold).
#pragma once

#include <gtest/gtest.h>

#include "pmf/target_id/identifier.h"

namespace pmf::target_id::testing {

inline void ExpectSameResult(const IdentifyResult& a, const IdentifyResult& b) {
  EXPECT_EQ(a.target, b.target);
  ASSERT_EQ(a.scores.size(), b.scores.size());
  for (std::size_t i = 0; i < a.scores.size(); ++i) {
    EXPECT_EQ(a.scores[i].score, b.scores[i].score) << "candidate " << i;
    EXPECT_EQ(a.scores[i].inliers, b.scores[i].inliers) << "candidate " << i;
    EXPECT_EQ(a.scores[i].model_image, b.scores[i].model_image) << "candidate " << i;
  }
  EXPECT_EQ(a.model_images_tried, b.model_images_tried);
}

}  // namespace pmf::target_id::testing
