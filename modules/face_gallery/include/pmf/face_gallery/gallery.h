// The persistent face gallery (reference.md 3.6): identities with up to
// max_embeddings_per_identity dlib face descriptors each, matched by L2
// distance like face_recognition (match when distance <= 0.6), the nearest
// identity winning (the original took the last match). Unknown faces become
// new unnamed identities when auto-learn is on; everything persists in a
// GalleryStore (one SQLite file by default, or a PostgreSQL database shared
// by a fleet of servers) so auto-learned faces survive a restart.
//
// Every mutation is one store transaction, committed (fsynced) before the
// in-memory index changes and before the call returns OK. The exception is a
// sighting that only moves last_seen forward: it is written when it is
// kLastSeenWriteIntervalMs ahead of the stored value (and at close), so a
// face seen at 30 frames per second costs no fsync per frame. Matching runs
// over the in-memory copy: all embeddings in one EmbeddingMatrix (an 8-bit
// copy scanned first, the float rows it may not rule out scanned again:
// the float scan's answers, ~2 ms a face at 500,000 rows).
//
// A shared store (docs/fleet.md): other servers write it too. CatchUp applies
// what they committed since the last change this gallery applied (a
// GalleryFollower calls it when the store announces a change, and every
// second regardless). While the database cannot be reached the gallery keeps
// matching from memory; a frame's faces are then matched but teach nothing,
// and every explicit write (Learn, Rename, Forget, SetAutoLearn) returns the
// store's Unavailable. Two servers that auto-learn one stranger at the same
// moment make two identities; CatchUp merges them (MergeDuplicatesLocked).
//
// Thread-safe: Find, List, Get and size take a shared lock, mutations an
// exclusive one.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <shared_mutex>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/face_gallery/embedding.h"
#include "pmf/face_gallery/embedding_matrix.h"
#include "pmf/face_gallery/frame_assignment.h"
#include "pmf/face_gallery/gallery_store.h"
#include "pmf/face_gallery/identity.h"

namespace pmf::face_gallery {

struct Match {
  Identity identity;
  float distance = 0;  // L2 to the identity's nearest stored embedding
  // [0, 1] = clamp(1 - distance / match_threshold, 0, 1): 1 for an identical
  // descriptor, 0 at the threshold. Linear because face_recognition's
  // distances have no calibrated probability behind them; this only orders
  // matches and says how far inside the threshold one is.
  float confidence = 0;
};

// [bytes] A face crop JPEG is a few KB (150x150 px, ~10 KB); the cap keeps a
// bad client from filling the disk through LearnFace.
inline constexpr std::size_t kMaxThumbnailBytes = std::size_t{1} << 20;

// [ms] How far an identity's last_seen may run ahead of its stored value
// before a sighting that adds nothing else is written: last_seen answers
// "when did we last see them", where 10 s is fine, and a kill loses at most
// that much of it (never an identity, a name or an embedding).
inline constexpr std::int64_t kLastSeenWriteIntervalMs = 10'000;

struct GalleryConfig {
  // SQLite file, e.g. <data-dir>/faces.db; parent directories are created.
  // Only for Open(config); a gallery over another store ignores it.
  std::filesystem::path path;
  // L2 distance at or below which a face matches. Stricter than
  // face_recognition's and dlib's 0.6 (reference.md 3.6; 99.38% on LFW),
  // which holds for large, well-lit, frontal faces but not for a robot's
  // group shots: over the usable faces of 19 real group photos
  // (tests/pipeline/labels/faces.txt) 11 of 209 different-person pairs of the
  // half the value was chosen on lie within 0.6, the nearest at 0.546, none
  // within 0.5; the other half has 2 of 136 within 0.6 and 1 within 0.5
  // (0.462). At 0.6 the gallery gave 5 and 8 of its identities to two
  // people; at 0.5, none. The cost, on dlib's johns chips: 5 of 275
  // same-person pairs lie above 0.5 (max 0.557), and an identity with
  // several stored views is matched by its nearest one.
  float match_threshold = 0.5f;
  // Repeated sightings add embeddings up to this many per identity. Several
  // views (frontal, turned, other light) make a person recognisable from more
  // angles; 20 leaves room for those while bounding memory and Find time:
  // 1000 identities x 20 x 512 B = 10 MB (plus a 2.5 MB 8-bit copy); a Find
  // scans every row, 1.9 ms at 500,000 (pmf-bench --fleet-gallery,
  // docs/fleet.md; tests/face_gallery/gallery_test.cc prints its timing).
  int max_embeddings_per_identity = 20;
  // A sighting closer than this to the identity's nearest stored embedding
  // is not stored: consecutive frames of a still face give descriptors about
  // this close, and storing them would fill the cap with copies of one view.
  // A sixth of the match threshold: far enough from it that a new view still
  // counts as new.
  float min_new_embedding_distance = 0.1f;
  // A match teaches its identity a new embedding only when at most this far
  // from it; a farther match within match_threshold is still reported but
  // leaves the identity as it was. A borderline embedding absorbed pulls an
  // identity toward the neighbours it almost matched, and each one makes the
  // next false match easier: on face-api sample2 an auto-learned stranger
  // matched two women (0.55 and 0.59 under the old 0.6 threshold) and then
  // people of three other photos. 0.05 inside the threshold: dlib's johns
  // same-person pairs have a median of 0.32 (docs/faces.md), so a person's
  // new views are still learned.
  float max_learn_distance = 0.45f;
  // A face a camera stream saw as identity X a moment ago, in the same place
  // (pipeline::StreamMemory: boxes that clearly continue each other), matches
  // X up to this distance instead of match_threshold: continuity is evidence
  // that separate photos lack, so dlib's own 0.6 holds there. Without it a
  // person turning their head on a stream whose identity has one stored view
  // would, at the next re-check beyond 0.5, become a new stranger.
  float tracked_match_threshold = 0.6f;
  // Unknown faces become new unnamed identities (SetAutoLearn changes it).
  bool auto_learn = true;
  // Identities the gallery holds at most. Bounds memory and the time of a
  // Find, which scans every embedding: 2000 x 20 x 512 B = 20 MB (~0.2 ms
  // at the 500,000-row rate of docs/fleet.md). A fleet's gallery raises it.
  // A full gallery still matches and updates; what a new face does then is
  // forget_strangers_when_full's.
  int max_identities = 2000;
  // A new face (an auto-learned stranger or a Learn name) in a full gallery
  // takes the place of the unnamed identity seen longest ago, forgotten as
  // Forget forgets; named identities are never forgotten this way. A robot in
  // a public place meets thousands of strangers: without this the gallery
  // fills in days and then learns nobody, not even whom it is asked to.
  // Off: a full gallery stops auto-learning and Learn of a new face is
  // RESOURCE_EXHAUSTED. Either way, a gallery of only named identities is
  // full for good (Learn says so) until ForgetFace makes room.
  bool forget_strangers_when_full = true;
  // Its keys in pmf-server's config file, relative to where the server places
  // this struct (docs/configuration.md).
  template <class Fields>
  void VisitFields(Fields& f) {
    f("match_threshold", match_threshold);
    f("auto_learn", auto_learn);
    f("max_embeddings_per_identity", max_embeddings_per_identity);
    f("max_identities", max_identities);
    f("min_new_embedding_distance", min_new_embedding_distance);
    f("max_learn_distance", max_learn_distance);
    f("tracked_match_threshold", tracked_match_threshold);
    f("forget_strangers_when_full", forget_strangers_when_full);
  }
  core::Status Validate() const;
};

class Gallery {
 public:
  // Opens or creates the SQLite file at config.path (schema, WAL) and loads
  // every embedding.
  static core::StatusOr<std::unique_ptr<Gallery>> Open(const GalleryConfig& config);
  // Over any store, loading every embedding from it. A shared store that
  // cannot be reached now gives an empty gallery that loads itself at the
  // first CatchUp that reaches it (until then it matches nobody and learns
  // nothing); any other failure fails the open.
  static core::StatusOr<std::unique_ptr<Gallery>> Open(const GalleryConfig& config,
                                                       std::unique_ptr<GalleryStore> store);
  // Writes last_seen values still ahead of the file (best effort).
  ~Gallery();
  Gallery(const Gallery&) = delete;
  Gallery& operator=(const Gallery&) = delete;

  // One face of a frame for ObserveFrame.
  struct Sighting {
    Embedding embedding;
    std::string_view thumbnail_jpeg;  // stored with the embedding; may be empty
    // The face passed the quality gate: it may teach the gallery (a new
    // embedding, a new identity). false: it is only matched, as Find.
    bool may_learn = true;
    // The identity a stream saw this person as a moment ago (empty: none):
    // matched up to tracked_match_threshold.
    std::string_view expected_id{};
  };
  struct Sighted {
    std::optional<Match> match;  // nullopt: nobody, and not learned
    bool learned_now = false;    // this call created match->identity
  };

  // Nearest identity over all stored embeddings; nullopt when the gallery is
  // empty, the nearest is beyond match_threshold or `e` is not finite.
  std::optional<Match> Find(const Embedding& e) const;

  // One observed face. A match adds the embedding (up to the cap, unless it
  // is a near-duplicate or beyond max_learn_distance), updates last_seen and
  // is returned. No match:
  // with auto-learn and room (max_identities, after forgetting the oldest
  // stranger when forget_strangers_when_full) a new unnamed identity
  // (auto_learned, distance 0, confidence 1; *learned_now = true), else
  // nullopt. `thumbnail_jpeg` (may
  // be empty) is stored with the embedding. `learned_now` may be null.
  // InvalidArgument for a non-finite embedding or an oversized thumbnail.
  core::StatusOr<std::optional<Match>> Observe(const Embedding& e, std::string_view thumbnail_jpeg,
                                               std::int64_t now_ms, bool* learned_now);

  // The faces of one frame at once, one Sighted per face: as Observe each,
  // except that two faces never get the same identity (AssignFacesOneToOne),
  // nor any face an identity of `taken_ids` (identities a stream carries for
  // other people of the frame). A face whose match went to a nearer face
  // matches its next nearest, or is a stranger: auto-learned when it may
  // learn. InvalidArgument as Observe for a face that may learn, before
  // anything changes; a face that may not and is not finite matches nobody.
  core::StatusOr<std::vector<Sighted>> ObserveFrame(std::span<const Sighting> faces,
                                                    std::span<const std::string> taken_ids,
                                                    std::int64_t now_ms);

  // Names the face: a matching identity gets the name and the embedding,
  // else a new named identity. InvalidArgument as Observe, and for a name
  // ValidateName rejects; ResourceExhausted when a new identity is needed,
  // the gallery holds max_identities and no stranger can make room.
  core::StatusOr<Identity> Learn(const Embedding& e, std::string_view name,
                                 std::string_view thumbnail_jpeg, std::int64_t now_ms);

  // In creation order.
  core::StatusOr<std::vector<Identity>> List() const;
  // NotFound for an unknown id.
  core::StatusOr<Identity> Get(std::string_view id) const;
  // The face crop stored with the identity's newest embedding (the store's
  // NewestThumbnail). NotFound for an unknown id or one without a crop.
  core::StatusOr<StoredThumbnail> Thumbnail(std::string_view id) const;
  // NotFound; InvalidArgument for a name ValidateName rejects.
  core::StatusOr<Identity> Rename(std::string_view id, std::string_view name);
  // Deletes the identity with every embedding and thumbnail row, leaving no
  // copy in the file or its WAL. NotFound for an unknown id.
  core::Status Forget(std::string_view id);

  // A store that is not shared keeps nothing: the server sets it from its
  // config at every start. A shared store keeps the fleet's switch and tells
  // the other servers; Unavailable while it cannot be reached.
  core::Status SetAutoLearn(bool on);
  bool auto_learn() const { return auto_learn_.load(std::memory_order_relaxed); }

  // Applies the changes other servers made to a shared store since the last
  // one applied here, then merges duplicate strangers among the identities
  // they brought; reloads everything when the store's log no longer reaches
  // back that far. OK at once for a store that is not shared. Unavailable
  // while the database cannot be reached (nothing applied, retried next time).
  core::Status CatchUp();
  // The last change applied (GallerySnapshot::change_seq).
  std::int64_t applied_change_seq() const;
  // The store's state of contact (GalleryStore::Health) and whether the
  // gallery has loaded from it (false only for a shared store unreachable
  // since the open).
  core::Status Health() const;
  bool loaded() const;
  GalleryStore& store() const { return *store_; }

  // Number of identities.
  std::size_t size() const;

 private:
  struct Nearest {
    std::size_t identity;  // index into identities_
    float distance;
  };

  Gallery(const GalleryConfig& config, std::unique_ptr<GalleryStore> store);
  // Unavailable naming the store while a shared store has not loaded.
  core::Status CheckLoadedLocked() const;
  // Replaces everything in memory with the store's snapshot.
  core::Status LoadLocked();
  void ClearLocked();
  // One change of ChangesSince. `erased` marks identities removed by the
  // batch (erased at its end, so indexes stay valid meanwhile); `arrived`
  // collects identities the batch created here, `early` embeddings whose
  // owner is not known yet (applied at the batch's end).
  void ApplyLocked(const GalleryChange& change, std::vector<bool>& erased,
                   std::vector<std::string>& arrived, std::vector<StoredEmbedding>& early);
  // `drop`'s embedding rows go to `keep`, whose seen times widen; `drop` is
  // marked in `erased`.
  void MergeLocked(std::size_t keep, std::size_t drop, std::vector<bool>& erased);
  // The merge policy of a shared store: an identity of `ids` that matches
  // another one (match_threshold, nearest over their embeddings) is the same
  // person learned twice when at least one of them is unnamed. The named one
  // is kept, else the one first seen earlier (then the smaller id), so that
  // every server decides alike; two named identities are left alone. Ids
  // whose merge could not be written stay in pending_merge_checks_.
  void MergeDuplicatesLocked(std::vector<std::string> ids);
  std::optional<Nearest> NearestLocked(const Embedding& e) const;
  // Every (face, identity) pair within match_threshold (a face's expected
  // identity: tracked_match_threshold), identities with taken[i] left out;
  // the distance is to the identity's nearest embedding.
  std::vector<FaceCandidate> CandidatesLocked(std::span<const Sighting> faces,
                                              const std::vector<bool>& taken) const;
  Match MakeMatch(std::size_t identity, float distance) const;
  core::StatusOr<Identity> UpdateLocked(std::size_t identity, float distance, const Embedding& e,
                                        std::string_view thumbnail_jpeg, std::int64_t now_ms,
                                        const std::string_view* new_name);
  core::StatusOr<Identity> CreateLocked(const Embedding& e, std::string_view name,
                                        bool auto_learned, std::string_view thumbnail_jpeg,
                                        std::int64_t now_ms);
  // Holds max_identities (or more, opened after the limit was lowered).
  // Call with mutex_ held.
  bool Full() const;
  // Room for one more identity: true when not Full(), or after forgetting
  // the unnamed identities seen longest ago (forget_strangers_when_full): one,
  // or as many as the limit needs after it was lowered, in one pass.
  // false, forgetting nobody, when too few are unnamed or with the option off.
  core::StatusOr<bool> MakeRoomLocked();
  void AppendEmbeddingLocked(std::size_t identity, const Embedding& e);
  void EraseLocked(std::size_t identity);
  // Every identity i with erased[i] (erased.size() == identities_.size()).
  void EraseLocked(const std::vector<bool>& erased);
  std::optional<std::size_t> IndexLocked(std::string_view id) const;

  const GalleryConfig config_;
  const std::unique_ptr<GalleryStore> store_;
  std::atomic<bool> auto_learn_;

  // Guarded by mutex_ (as the rest below).
  bool loaded_ = false;
  std::int64_t applied_change_seq_ = 0;
  std::vector<std::string> pending_merge_checks_;

  mutable std::shared_mutex mutex_;
  // Guarded by mutex_. identities_[i].embeddings counts the rows owned by i.
  std::vector<Identity> identities_;
  // stored_last_seen_ms_[i]: identities_[i].last_seen_ms as the file has it.
  std::vector<std::int64_t> stored_last_seen_ms_;
  std::map<std::string, std::size_t, std::less<>> index_by_id_;
  // Row r of the embedding matrix is owned by identities_[matrix_.owner(r)].
  EmbeddingMatrix matrix_;
};

}  // namespace pmf::face_gallery
