#include "pmf/face_gallery/gallery.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>
#include <utility>

#include "absl/strings/str_cat.h"
#include "pmf/core/uuid.h"
#include "pmf/face_gallery/sqlite_gallery_store.h"

namespace pmf::face_gallery {
namespace {

// Far beyond any real use; a typo like 2e9 would allocate without bound.
constexpr int kMaxEmbeddingsPerIdentityLimit = 10000;

core::Status CheckFace(const Embedding& e, std::string_view thumbnail_jpeg) {
  PMF_RETURN_IF_ERROR(CheckFinite(e));
  if (thumbnail_jpeg.size() > kMaxThumbnailBytes) {
    return absl::InvalidArgumentError(absl::StrCat("face thumbnail is ", thumbnail_jpeg.size(),
                                                   " bytes, at most ", kMaxThumbnailBytes));
  }
  return absl::OkStatus();
}

// The identity that survives a merge of two records of one person: the named
// one, else the one first seen earlier, else the smaller id. A pure function
// of the two rows, so every server of a fleet picks the same.
bool KeepFirst(const Identity& a, const Identity& b) {
  if (a.name.empty() != b.name.empty()) return !a.name.empty();
  if (a.first_seen_ms != b.first_seen_ms) return a.first_seen_ms < b.first_seen_ms;
  return a.id < b.id;
}

core::Status UnknownId(std::string_view id) {
  return absl::NotFoundError(absl::StrCat("no face identity with id \"", std::string(id), "\""));
}

}  // namespace

core::Status GalleryConfig::Validate() const {
  if (!std::isfinite(match_threshold) || match_threshold <= 0.0f) {
    return absl::InvalidArgumentError(
        absl::StrCat("match_threshold must be > 0, got ", match_threshold));
  }
  if (max_embeddings_per_identity < 1 ||
      max_embeddings_per_identity > kMaxEmbeddingsPerIdentityLimit) {
    return absl::InvalidArgumentError(absl::StrCat("max_embeddings_per_identity must be in [1, ",
                                                   kMaxEmbeddingsPerIdentityLimit, "], got ",
                                                   max_embeddings_per_identity));
  }
  if (!std::isfinite(min_new_embedding_distance) || min_new_embedding_distance < 0.0f ||
      min_new_embedding_distance >= match_threshold) {
    return absl::InvalidArgumentError(
        absl::StrCat("min_new_embedding_distance must be in [0, match_threshold), got ",
                     min_new_embedding_distance));
  }
  if (!std::isfinite(max_learn_distance) || max_learn_distance <= min_new_embedding_distance ||
      max_learn_distance > match_threshold) {
    return absl::InvalidArgumentError(absl::StrCat(
        "max_learn_distance must be in (min_new_embedding_distance, match_threshold], got ",
        max_learn_distance));
  }
  if (!std::isfinite(tracked_match_threshold) || tracked_match_threshold < match_threshold) {
    return absl::InvalidArgumentError(absl::StrCat(
        "tracked_match_threshold must be >= match_threshold, got ", tracked_match_threshold));
  }
  if (max_identities < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_identities must be >= 1, got ", max_identities));
  }
  return absl::OkStatus();
}

core::StatusOr<std::unique_ptr<Gallery>> Gallery::Open(const GalleryConfig& config) {
  PMF_RETURN_IF_ERROR(config.Validate());
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<GalleryStore> store, SqliteGalleryStore::Open(config.path));
  return Open(config, std::move(store));
}

core::StatusOr<std::unique_ptr<Gallery>> Gallery::Open(const GalleryConfig& config,
                                                       std::unique_ptr<GalleryStore> store) {
  PMF_RETURN_IF_ERROR(config.Validate());
  if (store == nullptr) return absl::InvalidArgumentError("face gallery store is null");
  auto gallery = std::unique_ptr<Gallery>(new Gallery(config, std::move(store)));
  std::unique_lock lock(gallery->mutex_);
  const core::Status loaded = gallery->LoadLocked();
  // A fleet server starts while its database is down and loads when it is
  // back (CatchUp); a lone server has nothing to wait for.
  if (!loaded.ok() && !(gallery->store_->shared() && absl::IsUnavailable(loaded))) return loaded;
  return gallery;
}

Gallery::Gallery(const GalleryConfig& config, std::unique_ptr<GalleryStore> store)
    : config_(config), store_(std::move(store)), auto_learn_(config.auto_learn) {}

Gallery::~Gallery() {
  std::unique_lock lock(mutex_);
  for (std::size_t i = 0; i < identities_.size(); ++i) {
    if (identities_[i].last_seen_ms == stored_last_seen_ms_[i]) continue;
    // Nothing to report to at close; the value is at most 10 s stale anyway.
    (void)store_->Update(identities_[i], /*embedding=*/nullptr, "", 0);
  }
}

void Gallery::ClearLocked() {
  identities_.clear();
  stored_last_seen_ms_.clear();
  index_by_id_.clear();
  matrix_ = EmbeddingMatrix(matrix_.kernel());
  loaded_ = false;
}

core::Status Gallery::LoadLocked() {
  PMF_ASSIGN_OR_RETURN(GallerySnapshot snapshot, store_->Load());
  ClearLocked();
  identities_ = std::move(snapshot.identities);
  for (std::size_t i = 0; i < identities_.size(); ++i) {
    index_by_id_.emplace(identities_[i].id, i);
    // Recounted while the embeddings are appended.
    identities_[i].embeddings = 0;
    stored_last_seen_ms_.push_back(identities_[i].last_seen_ms);
  }
  const std::vector<StoredEmbedding>& embeddings = snapshot.embeddings;
  matrix_.Reserve(embeddings.size());
  for (const StoredEmbedding& stored : embeddings) {
    const std::optional<std::size_t> owner = IndexLocked(stored.identity_id);
    if (!owner) {
      return absl::DataLossError(absl::StrCat(
          store_->Describe(), ": face embedding of unknown identity \"", stored.identity_id, "\""));
    }
    AppendEmbeddingLocked(*owner, stored.vector);
  }
  applied_change_seq_ = snapshot.change_seq;
  if (snapshot.auto_learn) auto_learn_.store(*snapshot.auto_learn, std::memory_order_relaxed);
  loaded_ = true;
  return absl::OkStatus();
}

std::optional<Match> Gallery::Find(const Embedding& e) const {
  std::shared_lock lock(mutex_);
  const std::optional<Nearest> nearest = NearestLocked(e);
  if (!nearest || !(nearest->distance <= config_.match_threshold)) return std::nullopt;
  return MakeMatch(nearest->identity, nearest->distance);
}

core::StatusOr<std::optional<Match>> Gallery::Observe(const Embedding& e,
                                                      std::string_view thumbnail_jpeg,
                                                      std::int64_t now_ms, bool* learned_now) {
  if (learned_now != nullptr) *learned_now = false;
  const Sighting face{e, thumbnail_jpeg, /*may_learn=*/true};
  PMF_ASSIGN_OR_RETURN(std::vector<Sighted> sighted,
                       ObserveFrame(std::span(&face, 1), /*taken_ids=*/{}, now_ms));
  if (learned_now != nullptr) *learned_now = sighted.front().learned_now;
  return std::move(sighted.front().match);
}

core::StatusOr<std::vector<Gallery::Sighted>> Gallery::ObserveFrame(
    std::span<const Sighting> faces, std::span<const std::string> taken_ids, std::int64_t now_ms) {
  // A face that only matches may be non-finite, as for Find: it matches
  // nobody (every distance is NaN).
  for (const Sighting& face : faces) {
    if (face.may_learn) PMF_RETURN_IF_ERROR(CheckFace(face.embedding, face.thumbnail_jpeg));
  }
  std::vector<Sighted> sighted(faces.size());
  if (faces.empty()) return sighted;
  std::unique_lock lock(mutex_);
  // Not loaded from a shared store yet: every face would look new.
  const bool may_write = loaded_;
  std::vector<bool> taken(identities_.size(), false);
  for (const std::string& id : taken_ids) {
    if (const std::optional<std::size_t> index = IndexLocked(id)) taken[*index] = true;
  }
  const std::vector<std::optional<FaceAssignment>> assigned =
      AssignFacesOneToOne(CandidatesLocked(faces, taken), faces.size());
  // Matches first: learning a stranger below may forget an old one, which
  // renumbers identities_.
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (!assigned[f]) continue;
    const auto [identity, distance] = *assigned[f];
    if (faces[f].may_learn) {
      const core::Status updated = UpdateLocked(identity, distance, faces[f].embedding,
                                                faces[f].thumbnail_jpeg, now_ms, nullptr)
                                       .status();
      // A shared store that is down: the match stands, the lesson is lost.
      if (!updated.ok() && !absl::IsUnavailable(updated)) return updated;
    }
    sighted[f].match = MakeMatch(identity, distance);
  }
  for (std::size_t f = 0; f < faces.size(); ++f) {
    if (assigned[f] || !faces[f].may_learn || !auto_learn() || !may_write) continue;
    core::StatusOr<bool> room = MakeRoomLocked();
    if (!room.ok() && absl::IsUnavailable(room.status())) break;
    PMF_RETURN_IF_ERROR(room.status());
    if (!*room) break;
    core::StatusOr<Identity> created_or = CreateLocked(
        faces[f].embedding, /*name=*/"", /*auto_learned=*/true, faces[f].thumbnail_jpeg, now_ms);
    // Unavailable: the stranger stays unknown until the database is back.
    if (!created_or.ok() && absl::IsUnavailable(created_or.status())) break;
    PMF_ASSIGN_OR_RETURN(Identity created, std::move(created_or));
    sighted[f].match = Match{std::move(created), /*distance=*/0.0f, /*confidence=*/1.0f};
    sighted[f].learned_now = true;
  }
  return sighted;
}

core::StatusOr<Identity> Gallery::Learn(const Embedding& e, std::string_view name,
                                        std::string_view thumbnail_jpeg, std::int64_t now_ms) {
  PMF_RETURN_IF_ERROR(ValidateName(name));
  PMF_RETURN_IF_ERROR(CheckFace(e, thumbnail_jpeg));
  std::unique_lock lock(mutex_);
  PMF_RETURN_IF_ERROR(CheckLoadedLocked());
  const std::optional<Nearest> nearest = NearestLocked(e);
  if (nearest && nearest->distance <= config_.match_threshold) {
    return UpdateLocked(nearest->identity, nearest->distance, e, thumbnail_jpeg, now_ms, &name);
  }
  PMF_ASSIGN_OR_RETURN(const bool room, MakeRoomLocked());
  if (!room) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the face gallery holds ", identities_.size(), " identities, its limit (",
                     "faces.max_identities), and ",
                     config_.forget_strangers_when_full ? "all are named"
                                                        : "faces.forget_strangers_when_full is off",
                     "; forget some (ForgetFace) or raise the limit"));
  }
  return CreateLocked(e, name, /*auto_learned=*/false, thumbnail_jpeg, now_ms);
}

core::StatusOr<std::vector<Identity>> Gallery::List() const {
  std::shared_lock lock(mutex_);
  PMF_RETURN_IF_ERROR(CheckLoadedLocked());
  return identities_;
}

core::StatusOr<Identity> Gallery::Get(std::string_view id) const {
  std::shared_lock lock(mutex_);
  PMF_RETURN_IF_ERROR(CheckLoadedLocked());
  const std::optional<std::size_t> index = IndexLocked(id);
  if (!index) return UnknownId(id);
  return identities_[*index];
}

core::StatusOr<StoredThumbnail> Gallery::Thumbnail(std::string_view id) const {
  // Exclusive: store calls come one at a time (gallery_store.h). A crop is
  // one indexed row, read in well under a millisecond from SQLite.
  std::unique_lock lock(mutex_);
  PMF_RETURN_IF_ERROR(CheckLoadedLocked());
  if (!IndexLocked(id)) return UnknownId(id);
  return store_->NewestThumbnail(id);
}

core::StatusOr<Identity> Gallery::Rename(std::string_view id, std::string_view name) {
  PMF_RETURN_IF_ERROR(ValidateName(name));
  std::unique_lock lock(mutex_);
  PMF_RETURN_IF_ERROR(CheckLoadedLocked());
  const std::optional<std::size_t> index = IndexLocked(id);
  if (!index) return UnknownId(id);
  Identity renamed = identities_[*index];
  renamed.name = name;
  PMF_RETURN_IF_ERROR(store_->Update(renamed, /*embedding=*/nullptr, "", 0));
  identities_[*index] = renamed;
  stored_last_seen_ms_[*index] = renamed.last_seen_ms;
  return renamed;
}

core::Status Gallery::Forget(std::string_view id) {
  std::unique_lock lock(mutex_);
  PMF_RETURN_IF_ERROR(CheckLoadedLocked());
  const std::optional<std::size_t> index = IndexLocked(id);
  if (!index) return UnknownId(id);
  PMF_RETURN_IF_ERROR(store_->Delete(id));
  EraseLocked(*index);
  // The rows are gone either way; an error here says copies may remain in
  // the WAL until the next checkpoint.
  return store_->EraseDeletedTraces();
}

core::Status Gallery::SetAutoLearn(bool on) {
  // The store first: a fleet switch that did not reach the database would
  // differ between servers.
  PMF_RETURN_IF_ERROR(store_->SetAutoLearn(on));
  auto_learn_.store(on, std::memory_order_relaxed);
  return absl::OkStatus();
}

core::Status Gallery::CatchUp() {
  if (!store_->shared()) return absl::OkStatus();
  std::unique_lock lock(mutex_);
  if (!loaded_) return LoadLocked();
  // Bounded: a store returns a batch at a time, and a fleet that writes
  // faster than this applies is caught up over several calls.
  constexpr int kMaxBatchesPerCall = 100;
  std::vector<std::string> arrived = std::move(pending_merge_checks_);
  pending_merge_checks_.clear();
  for (int batch_index = 0; batch_index < kMaxBatchesPerCall; ++batch_index) {
    core::StatusOr<ChangeBatch> batch = store_->ChangesSince(applied_change_seq_);
    if (!batch.ok()) {
      pending_merge_checks_ = std::move(arrived);
      return batch.status();
    }
    if (batch->reload_needed) {
      arrived.clear();
      PMF_RETURN_IF_ERROR(LoadLocked());
      break;
    }
    if (batch->changes.empty()) {
      applied_change_seq_ = batch->last_seq;
      break;
    }
    std::vector<bool> erased(identities_.size(), false);
    std::vector<StoredEmbedding> early;
    for (const GalleryChange& change : batch->changes) {
      ApplyLocked(change, erased, arrived, early);
    }
    erased.resize(identities_.size(), false);
    for (const StoredEmbedding& row : early) {
      const std::optional<std::size_t> owner = IndexLocked(row.identity_id);
      if (owner && !erased[*owner]) AppendEmbeddingLocked(*owner, row.vector);
    }
    EraseLocked(erased);
    applied_change_seq_ = batch->last_seq;
  }
  MergeDuplicatesLocked(std::move(arrived));
  return absl::OkStatus();
}

std::int64_t Gallery::applied_change_seq() const {
  std::shared_lock lock(mutex_);
  return applied_change_seq_;
}

core::Status Gallery::Health() const { return store_->Health(); }

bool Gallery::loaded() const {
  std::shared_lock lock(mutex_);
  return loaded_;
}

core::Status Gallery::CheckLoadedLocked() const {
  if (loaded_) return absl::OkStatus();
  return absl::UnavailableError(absl::StrCat("the face gallery has not loaded from ",
                                             store_->Describe(),
                                             " yet: the database has been unreachable since the "
                                             "server started"));
}

void Gallery::ApplyLocked(const GalleryChange& change, std::vector<bool>& erased,
                          std::vector<std::string>& arrived, std::vector<StoredEmbedding>& early) {
  erased.resize(identities_.size(), false);
  const std::optional<std::size_t> index =
      change.identity_id.empty() ? std::nullopt : IndexLocked(change.identity_id);
  const bool live = index && !erased[*index];
  switch (change.kind) {
    case GalleryChange::Kind::kIdentity: {
      if (!change.identity) return;  // deleted since; its kForget follows
      const Identity& row = *change.identity;
      if (live) {
        Identity& mine = identities_[*index];
        mine.name = row.name;
        mine.first_seen_ms = row.first_seen_ms;
        mine.auto_learned = row.auto_learned;
        // Our own sightings may be ahead of the row; never move backwards.
        mine.last_seen_ms = std::max(mine.last_seen_ms, row.last_seen_ms);
        stored_last_seen_ms_[*index] = std::max(stored_last_seen_ms_[*index], row.last_seen_ms);
        return;
      }
      if (index) return;  // erased earlier in this batch: ids are never reused
      Identity added = row;
      added.embeddings = 0;  // counted as its kEmbedding changes arrive
      index_by_id_.emplace(added.id, identities_.size());
      stored_last_seen_ms_.push_back(added.last_seen_ms);
      identities_.push_back(std::move(added));
      erased.push_back(false);
      arrived.push_back(row.id);
      return;
    }
    case GalleryChange::Kind::kEmbedding:
      if (!change.embedding) return;  // deleted since
      if (live) {
        AppendEmbeddingLocked(*index, *change.embedding);
      } else if (!index) {
        // A merge renames the owner of older embedding rows, so one may come
        // before its owner's kIdentity: kept for the end of the batch.
        early.push_back({change.identity_id, *change.embedding});
      }
      return;
    case GalleryChange::Kind::kForget:
      if (live) erased[*index] = true;
      return;
    case GalleryChange::Kind::kMerge: {
      if (!live) return;
      const std::optional<std::size_t> keep = IndexLocked(change.merged_into);
      if (keep && !erased[*keep]) {
        MergeLocked(*keep, *index, erased);
      } else {
        erased[*index] = true;
      }
      return;
    }
    case GalleryChange::Kind::kAutoLearn:
      auto_learn_.store(change.auto_learn, std::memory_order_relaxed);
      return;
    case GalleryChange::Kind::kWipe:
      std::fill(erased.begin(), erased.end(), true);
      return;
  }
}

void Gallery::MergeLocked(std::size_t keep, std::size_t drop, std::vector<bool>& erased) {
  matrix_.ReassignOwner(drop, keep);
  Identity& kept = identities_[keep];
  const Identity& dropped = identities_[drop];
  kept.embeddings += dropped.embeddings;
  kept.first_seen_ms = std::min(kept.first_seen_ms, dropped.first_seen_ms);
  kept.last_seen_ms = std::max(kept.last_seen_ms, dropped.last_seen_ms);
  identities_[drop].embeddings = 0;
  erased.resize(identities_.size(), false);
  erased[drop] = true;
}

void Gallery::MergeDuplicatesLocked(std::vector<std::string> ids) {
  std::vector<bool> erased(identities_.size(), false);
  for (const std::string& id : ids) {
    const std::optional<std::size_t> arrived = IndexLocked(id);
    if (!arrived || erased[*arrived]) continue;
    // Its embeddings, as faces to match against every other identity.
    std::vector<Sighting> faces;
    for (std::size_t r = 0; r < matrix_.rows(); ++r) {
      if (matrix_.owner(r) != *arrived) continue;
      Sighting& face = faces.emplace_back();
      face.may_learn = false;
      std::copy_n(matrix_.row(r), kEmbeddingSize, face.embedding.begin());
    }
    std::vector<bool> excluded = erased;
    excluded[*arrived] = true;
    std::optional<FaceCandidate> nearest;
    for (const FaceCandidate& candidate : CandidatesLocked(faces, excluded)) {
      if (!nearest || candidate.distance < nearest->distance) nearest = candidate;
    }
    if (!nearest) continue;
    const Identity& other = identities_[nearest->identity];
    const Identity& mine = identities_[*arrived];
    if (!other.name.empty() && !mine.name.empty()) continue;
    const bool keep_mine = KeepFirst(mine, other);
    const std::size_t keep = keep_mine ? *arrived : nearest->identity;
    const std::size_t drop = keep_mine ? nearest->identity : *arrived;
    const core::Status merged = store_->Merge(identities_[keep].id, identities_[drop].id);
    if (merged.ok()) {
      MergeLocked(keep, drop, erased);
    } else if (absl::IsUnavailable(merged)) {
      pending_merge_checks_.push_back(id);
    }
    // NotFound: another server merged (or forgot) them first; its change
    // brings the result.
  }
  EraseLocked(erased);
}

std::size_t Gallery::size() const {
  std::shared_lock lock(mutex_);
  return identities_.size();
}

std::optional<Gallery::Nearest> Gallery::NearestLocked(const Embedding& e) const {
  // Every caller compares the distance with match_threshold: passing it lets
  // the matrix skip more rows; the answer within it is the float scan's.
  const std::optional<EmbeddingMatrix::Hit> hit = matrix_.Nearest(e, config_.match_threshold);
  if (!hit) return std::nullopt;
  return Nearest{hit->owner, hit->distance};
}

std::vector<FaceCandidate> Gallery::CandidatesLocked(std::span<const Sighting> faces,
                                                     const std::vector<bool>& taken) const {
  std::vector<Embedding> embeddings;
  std::vector<std::optional<std::size_t>> expected;
  std::vector<float> limits;
  for (const Sighting& face : faces) {
    embeddings.push_back(face.embedding);
    expected.push_back(face.expected_id.empty() ? std::nullopt : IndexLocked(face.expected_id));
    limits.push_back(expected.back() ? config_.tracked_match_threshold : config_.match_threshold);
  }
  // One pass over the embedding matrix for all faces.
  const std::vector<std::vector<EmbeddingMatrix::OwnerHit>> nearest =
      matrix_.NearestPerOwner(embeddings, limits, taken);
  std::vector<FaceCandidate> candidates;
  for (std::size_t f = 0; f < faces.size(); ++f) {
    for (const auto& [identity, distance] : nearest[f]) {
      const float limit =
          expected[f] == identity ? config_.tracked_match_threshold : config_.match_threshold;
      if (distance <= limit) candidates.push_back({f, identity, distance});
    }
  }
  return candidates;
}

Match Gallery::MakeMatch(std::size_t identity, float distance) const {
  const float confidence = std::clamp(1.0f - distance / config_.match_threshold, 0.0f, 1.0f);
  return Match{identities_[identity], distance, confidence};
}

core::StatusOr<Identity> Gallery::UpdateLocked(std::size_t identity, float distance,
                                               const Embedding& e, std::string_view thumbnail_jpeg,
                                               std::int64_t now_ms,
                                               const std::string_view* new_name) {
  Identity updated = identities_[identity];
  if (new_name != nullptr) updated.name = *new_name;
  // Calls racing with slightly different clocks never move it backwards.
  updated.last_seen_ms = std::max(updated.last_seen_ms, now_ms);
  // `distance` is to the nearest embedding overall, which is this identity's
  // nearest one: the near-duplicate test needs no second scan.
  // A borderline match (beyond max_learn_distance) is reported, not learned
  // from; LearnFace (a name given) is taken at its word.
  const bool store_embedding = updated.embeddings < config_.max_embeddings_per_identity &&
                               distance >= config_.min_new_embedding_distance &&
                               (new_name != nullptr || distance <= config_.max_learn_distance);
  if (!store_embedding && new_name == nullptr &&
      updated.last_seen_ms - stored_last_seen_ms_[identity] < kLastSeenWriteIntervalMs) {
    identities_[identity] = updated;  // only last_seen moved; written later
    return updated;
  }
  PMF_RETURN_IF_ERROR(
      store_->Update(updated, store_embedding ? &e : nullptr, thumbnail_jpeg, now_ms));
  identities_[identity] = updated;
  stored_last_seen_ms_[identity] = updated.last_seen_ms;
  if (store_embedding) AppendEmbeddingLocked(identity, e);
  return identities_[identity];
}

bool Gallery::Full() const {
  return identities_.size() >= static_cast<std::size_t>(config_.max_identities);
}

core::StatusOr<bool> Gallery::MakeRoomLocked() {
  if (!Full()) return true;
  if (!config_.forget_strangers_when_full) return false;
  // Usually one; more when the gallery was opened after the limit was lowered.
  const std::size_t excess =
      identities_.size() - static_cast<std::size_t>(config_.max_identities) + 1;
  std::vector<std::size_t> strangers;
  for (std::size_t i = 0; i < identities_.size(); ++i) {
    if (identities_[i].name.empty()) strangers.push_back(i);
  }
  // Forgetting fewer than that would make no room: then forget nobody.
  if (strangers.size() < excess) return false;
  std::partial_sort(strangers.begin(), strangers.begin() + static_cast<std::ptrdiff_t>(excess),
                    strangers.end(), [&](std::size_t a, std::size_t b) {
                      return identities_[a].last_seen_ms < identities_[b].last_seen_ms;
                    });
  std::vector<bool> forgotten(identities_.size(), false);
  core::Status deleted = absl::OkStatus();
  for (std::size_t k = 0; k < excess && deleted.ok(); ++k) {
    deleted = store_->Delete(identities_[strangers[k]].id);
    if (deleted.ok()) forgotten[strangers[k]] = true;
  }
  // What the file no longer has, memory must not keep, failure or not.
  EraseLocked(forgotten);
  PMF_RETURN_IF_ERROR(deleted);
  // As Forget: no copy of the strangers' faces stays in the WAL. Best
  // effort: the rows are gone either way, and a failed checkpoint must not
  // fail the Analyze that met a new face (the next one truncates it).
  (void)store_->EraseDeletedTraces();
  return !Full();
}

core::StatusOr<Identity> Gallery::CreateLocked(const Embedding& e, std::string_view name,
                                               bool auto_learned, std::string_view thumbnail_jpeg,
                                               std::int64_t now_ms) {
  Identity identity;
  // 122 random bits make a collision practically impossible; the loop keeps
  // it impossible.
  do {
    identity.id = core::NewUuidV4();
  } while (index_by_id_.contains(identity.id));
  identity.name = name;
  identity.first_seen_ms = now_ms;
  identity.last_seen_ms = now_ms;
  identity.auto_learned = auto_learned;
  PMF_RETURN_IF_ERROR(store_->Insert(identity, &e, thumbnail_jpeg, now_ms));
  const std::size_t index = identities_.size();
  identities_.push_back(identity);
  stored_last_seen_ms_.push_back(identity.last_seen_ms);
  index_by_id_.emplace(identity.id, index);
  AppendEmbeddingLocked(index, e);
  return identities_[index];
}

void Gallery::AppendEmbeddingLocked(std::size_t identity, const Embedding& e) {
  matrix_.Append(e, identity);
  ++identities_[identity].embeddings;
}

// Keeps creation order: later identities move down one index, and the
// embedding rows are compacted in place.
void Gallery::EraseLocked(std::size_t identity) {
  std::vector<bool> erased(identities_.size(), false);
  erased[identity] = true;
  EraseLocked(erased);
}

void Gallery::EraseLocked(const std::vector<bool>& erased) {
  // One pass over each array, whatever the number erased: old index -> new.
  std::vector<std::size_t> new_index(identities_.size());
  std::size_t kept = 0;
  for (std::size_t i = 0; i < identities_.size(); ++i) {
    if (erased[i]) {
      index_by_id_.erase(identities_[i].id);
      continue;
    }
    new_index[i] = kept;
    if (kept != i) {
      identities_[kept] = std::move(identities_[i]);
      stored_last_seen_ms_[kept] = stored_last_seen_ms_[i];
    }
    ++kept;
  }
  identities_.resize(kept);
  stored_last_seen_ms_.resize(kept);
  for (auto& [id, index] : index_by_id_) index = new_index[index];
  // The matrix renumbers its owners as new_index does.
  matrix_.EraseOwners(erased);
}

std::optional<std::size_t> Gallery::IndexLocked(std::string_view id) const {
  const auto it = index_by_id_.find(id);
  if (it == index_by_id_.end()) return std::nullopt;
  return it->second;
}

}  // namespace pmf::face_gallery
