// A pass for the people the whole-frame pass never sees. MoveNet Lightning
// reads a whole frame at 256x192: a 768x576 frame is shrunk 3x, and a walker
// 60-90 px tall (a person 6-9 m from a robot's 640x480 camera) is 20-30 px in
// the network's input, often too small for a person-centre peak at all (on
// vtest.avi whole frames found 60 % of such people; the second look,
// small_people.h, only revisits people already found).
//
// This pass runs the same network on a few tiles cut from the band of the
// frame where people that far away stand (for a level camera: around the
// horizon, the frame's middle; configurable), each tile letterboxed into the
// network's input on its own, so the people in it are input height / band
// height times larger than in the whole-frame pass (band 60 % of the frame:
// 1.67x). Its people are merged with the whole-frame pass's: a tile person
// that is the same as one already found is dropped (the whole-frame one is
// kept, so a near person keeps the keypoints of the view that holds all of
// him), and so is a piece of one (its box mostly inside his) and one cut by a
// tile's inner edge (the neighbouring tile or
// the whole frame holds him). Cost: one forward pass per tile.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include "pmf/core/person.h"
#include "pmf/core/status.h"
#include "pmf/pose/movenet.h"

namespace pmf::pose {

struct FarPeopleConfig {
  // Tiles side by side across the band, one forward pass each (~9 ms at
  // 256x192 on the 2-core dev machine, docs/speed.md); 0 disables the pass.
  // A tile is as wide as the band is tall times the input's aspect (or a
  // 1/tiles share of the width when that is wider); the tiles are spread
  // evenly from the left edge to the right, overlapping where they must.
  // Two tiles of a 60 % band of a 4:3 frame overlap by a fifth of its width.
  int tiles = 2;
  // The band, as fractions of the frame's height from its top: where people
  // seen small stand. For a level camera the horizon is the frame's middle:
  // a person 1.7 m tall 10 m from a camera 1.15 m high (Pepper's head,
  // 640x480, 44 degrees vertical field) spans rows 0.43-0.64 of the frame,
  // at 7 m 0.40-0.70, so 0.15-0.75 holds them with the head pitched down by
  // up to 12 degrees, or up by up to 2 (7 m) to 5 (10 m) degrees; another
  // mounting wants its own band. On vtest.avi (a camera high above a
  // forecourt) the far walkers stand between rows 0.17 and 0.65.
  float band_top = 0.15f;     // [0, 1)
  float band_bottom = 0.75f;  // (band_top, 1]
  // A tile person whose person score is below this is dropped. 0.1, the
  // decoder's own floor (decoder.h): on vtest's tuning half 0.2 lost 7 of 68
  // people and added no true one, and no tile false person was left at 0.1
  // once pieces of people were dropped (part_of_fraction).
  float min_person_score = 0.1f;  // [0, 1]
  // A tile person is the same as a person already found when their boxes
  // overlap at least this much (intersection over union) or each box holds
  // the other's centre.
  float same_person_overlap = 0.3f;  // [0, 1]
  // A tile person whose box lies at least this much (share of its own area)
  // inside a person already found is a part of him (a head and shoulders, a
  // leg: on vtest's tuning half such pieces were the tiles' only false people).
  float part_of_fraction = 0.6f;  // (0, 1]
  // [px] A tile person whose box comes this near a tile's inner edge (an edge
  // that is not the frame's) may be cut there, and is dropped.
  int edge_margin_px = 2;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("tiles", tiles);
    f("band_top", band_top);
    f("band_bottom", band_bottom);
    f("min_person_score", min_person_score);
    f("same_person_overlap", same_person_overlap);
    f("part_of_fraction", part_of_fraction);
    f("edge_margin_px", edge_margin_px);
  }
  core::Status Validate() const;
};

// The tiles' rectangles in a frame of `frame` size for an input of `input`
// size (empty when config.tiles is 0 or the frame is too small to tile).
std::vector<cv::Rect> FarPeopleTiles(cv::Size frame, cv::Size input, const FarPeopleConfig& config);

// Adds to `people` (the detector's results on `bgr`) the people the tiles
// find that are nobody in `people` already.
core::Status FindFarPeople(MoveNetDetector& detector, const cv::Mat& bgr,
                           const FarPeopleConfig& config, std::vector<core::Person>& people);

// Adds to `people` those of `found` (tile people in frame coordinates) that
// are nobody in `people` already, the most confident first where two of
// `found` are the same person: FindFarPeople's merge, also for tile people a
// stream carries from an earlier frame (pipeline/far_people_reuse.h).
void MergeFarPeople(std::vector<core::Person> found, const FarPeopleConfig& config,
                    std::vector<core::Person>& people);

// Whether two boxes are the same person by the rule above.
bool SamePerson(const core::Box& a, const core::Box& b, double min_overlap);

// [0, 1] how much of `part`'s area lies inside `whole`.
double ShareInside(const core::Box& part, const core::Box& whole);

}  // namespace pmf::pose
