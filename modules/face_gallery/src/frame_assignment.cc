#include "pmf/face_gallery/frame_assignment.h"

#include <algorithm>
#include <unordered_set>

namespace pmf::face_gallery {

std::vector<std::optional<FaceAssignment>> AssignFacesOneToOne(
    std::vector<FaceCandidate> candidates, std::size_t faces) {
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const FaceCandidate& a, const FaceCandidate& b) {
                     if (a.distance != b.distance) return a.distance < b.distance;
                     return a.face < b.face;
                   });
  std::vector<std::optional<FaceAssignment>> assigned(faces);
  std::unordered_set<std::size_t> taken;
  for (const FaceCandidate& candidate : candidates) {
    if (candidate.face >= faces || assigned[candidate.face] || taken.contains(candidate.identity)) {
      continue;
    }
    assigned[candidate.face] = FaceAssignment{candidate.identity, candidate.distance};
    taken.insert(candidate.identity);
  }
  return assigned;
}

}  // namespace pmf::face_gallery
