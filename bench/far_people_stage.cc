#include "far_people_stage.h"

namespace pmf::bench {

FarPeopleCosts TimeFarPeople(pose::MoveNetDetector& detector, const std::vector<cv::Mat>& frames,
                             const pose::FarPeopleConfig& config, int runs) {
  FarPeopleCosts costs;
  costs.frames = static_cast<int>(frames.size());
  std::vector<double> whole, far;
  for (int run = 0; run < runs; ++run) {
    for (const cv::Mat& frame : frames) {
      std::vector<core::Person> people;
      whole.push_back(Time([&] {
        auto found = detector.Detect(frame);
        if (found.ok()) people = *std::move(found);
      }));
      const std::size_t before = people.size();
      far.push_back(Time([&] { (void)pose::FindFarPeople(detector, frame, config, people); }));
      if (run == 0) costs.added += static_cast<int>(people.size() - before);
    }
  }
  if (!frames.empty()) {
    const cv::Size input(detector.config().input_width, detector.config().input_height);
    costs.tiles =
        static_cast<int>(pose::FarPeopleTiles(frames.front().size(), input, config).size());
  }
  costs.whole_frame = Summarise(whole);
  costs.far_pass = Summarise(far);
  return costs;
}

}  // namespace pmf::bench
