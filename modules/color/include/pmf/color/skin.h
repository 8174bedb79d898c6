// Bare skin inside a clothing region (a low neckline, bare arms across the
// torso, bare thighs under a short skirt) is not the garment's colour. On the
// labelled group photos skin was the largest cluster of several shirt regions
// and named the shirt "chocolate" or "peru" (tests/pipeline/labels/people.txt).
#pragma once

#include <opencv2/core.hpp>

namespace pmf::color {

// Chai & Ngan's skin box in YCbCr (IEEE Trans. CSVT 9(4), 1999: Cr in
// [133, 173], Cb in [77, 127]), with luma Y >= 40 so that dark noise whose
// chroma happens to fall in the box is not called skin. Beige, tan and light
// brown garments fall in the box too; DominantColors therefore only drops
// skin pixels when enough other pixels remain (ColorConfig::min_garment_share).
bool LooksLikeSkin(cv::Vec3b rgb);

}  // namespace pmf::color
