// Which identity each face of one frame is: two faces seen at once are two
// people, so an identity goes to one face at most. The nearest pairs are
// settled first (greedy on distance, as the tracker's default association):
// a face whose nearest identity was taken by a nearer face gets its next
// nearest within the threshold, or none.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace pmf::face_gallery {

// A face and an identity it is within the match threshold of.
struct FaceCandidate {
  std::size_t face = 0;
  std::size_t identity = 0;
  float distance = 0.0f;  // L2 to the identity's nearest stored embedding
};

struct FaceAssignment {
  std::size_t identity = 0;
  float distance = 0.0f;
};

// One entry per face (`faces` of them): its identity, or nullopt. Each
// identity appears at most once; ties go to the lower face index.
std::vector<std::optional<FaceAssignment>> AssignFacesOneToOne(
    std::vector<FaceCandidate> candidates, std::size_t faces);

}  // namespace pmf::face_gallery
