// Where the face gallery keeps its identities and embeddings: the interface
// under Gallery. Gallery keeps the matching index in memory and calls this to
// make every change durable before it changes that index. Implementations:
// SqliteGalleryStore (one file, one server: the embedded default) and
// PostgresGalleryStore (one database shared by a fleet of servers, issue 22).
// Same semantics and error codes for each: NotFound for an unknown id,
// DataLoss for damaged rows, FailedPrecondition for a store that is not a
// gallery, has a newer schema or is held by another process, Unavailable for
// a database that cannot be reached now (a shared store; retried by itself).
//
// A shared store has other writers. Each of its commits gets the next number
// of a change sequence, in commit order; a server catches up on what the
// others did by asking for the changes after the last number it applied
// (ChangesSince), woken by WaitForChange, so one that missed notifications
// (restart, network cut) still catches up.
//
// Thread-safety: WaitForChange and Health may be called from any thread at
// any time; every other call comes one at a time (Gallery's lock).
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/face_gallery/embedding.h"
#include "pmf/face_gallery/identity.h"

namespace pmf::face_gallery {

struct StoredEmbedding {
  std::string identity_id;
  Embedding vector{};
};

// Everything the store holds, as of one moment (one read transaction).
// A face crop as stored with one embedding row.
struct StoredThumbnail {
  std::string jpeg;
  std::int64_t seen_ms = 0;  // [ms] server clock: when the crop was taken
};

struct GallerySnapshot {
  std::vector<Identity> identities;         // creation order, `embeddings` counted
  std::vector<StoredEmbedding> embeddings;  // insertion order
  // The change sequence number of the last commit the snapshot includes;
  // ChangesSince(change_seq) returns what came after. 0 for a store without
  // a change log (SQLite).
  std::int64_t change_seq = 0;
  // The fleet's auto-learn switch once a server has set it (SetAutoLearn);
  // nullopt: never set, or a store that does not keep it (SQLite).
  std::optional<bool> auto_learn;
};

// One committed change, as ChangesSince reports it.
struct GalleryChange {
  enum class Kind {
    kIdentity,   // created or changed: `identity` is the row as it is now
    kEmbedding,  // `identity_id` gained `embedding`
    kForget,     // `identity_id` and all its rows are gone
    kMerge,      // `identity_id`'s embeddings now belong to `merged_into`; it is gone
    kAutoLearn,  // the fleet's auto-learn switch is now `auto_learn`
    kWipe,       // every identity is gone (pmf-server --wipe)
  };
  std::int64_t seq = 0;
  Kind kind = Kind::kIdentity;
  std::string identity_id;
  // kIdentity: nullopt when the identity was deleted since (a later kForget
  // or kMerge follows).
  std::optional<Identity> identity;
  // kEmbedding: nullopt when the row was deleted since.
  std::optional<Embedding> embedding;
  std::string merged_into;  // kMerge
  bool auto_learn = false;  // kAutoLearn
};

struct ChangeBatch {
  // Ascending seq, each after the asked number; commits of this store object
  // itself are left out (its caller applied them when they returned OK).
  std::vector<GalleryChange> changes;
  // Where the next ChangesSince starts: the last seq looked at, own ones too.
  std::int64_t last_seq = 0;
  // The log was pruned past the asked number: what happened in between is
  // lost, so the caller must Load() again. `changes` is then empty.
  bool reload_needed = false;
};

class GalleryStore {
 public:
  virtual ~GalleryStore() = default;

  // Names the store in messages (a path or a URL; never a password).
  virtual std::string Describe() const = 0;
  // Other processes write this store too: Gallery must follow its changes.
  virtual bool shared() const { return false; }

  virtual core::StatusOr<GallerySnapshot> Load() = 0;

  // One transaction: the identity row and, when `embedding` is not null, one
  // embedding row with `thumbnail_jpeg` (may be empty) seen at `seen_ms`.
  virtual core::Status Insert(const Identity& identity, const Embedding* embedding,
                              std::string_view thumbnail_jpeg, std::int64_t seen_ms) = 0;
  // One transaction: the identity's name and last_seen_ms and, when
  // `embedding` is not null, one more embedding row. NotFound when no row
  // has identity.id.
  virtual core::Status Update(const Identity& identity, const Embedding* embedding,
                              std::string_view thumbnail_jpeg, std::int64_t seen_ms) = 0;
  // The non-empty thumbnail of `id`'s newest embedding row (latest seen_ms,
  // then the row inserted last). NotFound when the identity has none.
  virtual core::StatusOr<StoredThumbnail> NewestThumbnail(std::string_view id) = 0;

  // One transaction: the identity and all its embedding and thumbnail rows.
  // NotFound when no row has `id`.
  virtual core::Status Delete(std::string_view id) = 0;
  // One transaction: `drop`'s embeddings (and thumbnails) move to `keep`,
  // whose first_seen_ms/last_seen_ms become the earlier/later of the two,
  // and `drop` is deleted. NotFound when either is missing (another server
  // merged or forgot it first).
  virtual core::Status Merge(std::string_view keep, std::string_view drop) = 0;
  // One transaction: every identity, embedding and thumbnail row.
  virtual core::Status Wipe() = 0;
  // After Delete, Merge or Wipe: erases what the store keeps of deleted rows
  // outside its live tables (a log, freed pages), so a forgotten face leaves
  // no trace.
  virtual core::Status EraseDeletedTraces() = 0;

  // The fleet's auto-learn switch, kept and announced to the other servers.
  // A store that is not shared keeps nothing (the server's config decides at
  // every start) and returns OK.
  virtual core::Status SetAutoLearn(bool on) = 0;

  // What other writers committed after `seq`. A store that is not shared
  // returns an empty batch with last_seq = seq.
  virtual core::StatusOr<ChangeBatch> ChangesSince(std::int64_t seq) = 0;
  // Returns when another writer may have committed something (true) or after
  // `timeout` (false). Unavailable, at once or after the timeout, while the
  // database cannot be reached. A store that is not shared sleeps `timeout`.
  virtual core::StatusOr<bool> WaitForChange(std::chrono::milliseconds timeout) = 0;
  // The outcome of the store's latest contact with its database: OK, or
  // Unavailable naming it. No I/O (health checks call it).
  virtual core::Status Health() const = 0;
};

}  // namespace pmf::face_gallery
