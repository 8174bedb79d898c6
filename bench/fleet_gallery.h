// pmf-bench --fleet-gallery (issue 22): a fleet's face gallery of 100,000
// identities x 5 embeddings (dlib-shaped synthetic descriptors, fixed seed;
// tests/face_gallery_matrix/dlib_shaped.h).
//   a) match time per face: Gallery::Find, and Gallery::ObserveFrame with 1
//      and 4 faces per frame (faces that may not learn: matching alone),
//      each against the plain float scan Gallery ran before EmbeddingMatrix,
//      timed in the same run over the same rows; and EmbeddingMatrix::Nearest
//      with every kernel this CPU runs;
//   b) start-up: Gallery::Open loading that gallery from PostgreSQL;
//   c) learn throughput: two Gallery objects, each with its own store
//      connection as two pmf-servers would have, learning new faces at once,
//      against one alone.
// b) and c) need a PostgreSQL store in the build and a server: `--fleet-postgres URL`
// for one that runs, else a private one started as the tests start theirs
// (tests/store/postgres_server.h).
#pragma once

#include <string>

namespace pmf::bench {

struct FleetGalleryOptions {
  int identities = 100'000;
  int views = 5;             // embeddings per identity
  int searches = 200;        // timed faces per row
  int learns = 200;          // LearnFace calls per server in c)
  std::string postgres_url;  // empty: start a private server
  bool skip_postgres = false;
};

// Prints the figures; returns the process exit code.
int RunFleetGallery(const FleetGalleryOptions& options);

}  // namespace pmf::bench
