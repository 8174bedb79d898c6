// The stores under pmf-bench --fleet-gallery's galleries (fleet_gallery.h):
// one in memory for the match rows, PostgreSQL for start-up and learning.
#pragma once

#include <memory>

#include "fleet_gallery.h"
#include "pmf/face_gallery/gallery_store.h"

namespace pmf::bench {

// Loads `snapshot` and takes every write without keeping it: the match rows
// time Gallery's in-memory matching, which does not touch the store.
std::unique_ptr<face_gallery::GalleryStore> MemoryStore(face_gallery::GallerySnapshot snapshot);

// b) and c) of fleet_gallery.h over `snapshot`'s rows; returns the exit code.
int RunFleetStore(const FleetGalleryOptions& options,
                  const face_gallery::GallerySnapshot& snapshot);

}  // namespace pmf::bench
