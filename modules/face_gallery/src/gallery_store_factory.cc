#include "pmf/face_gallery/gallery_store_factory.h"

#include "absl/strings/str_cat.h"

#include "pmf/face_gallery/postgres_gallery_store.h"
#include "pmf/face_gallery/sqlite_gallery_store.h"

namespace pmf::face_gallery {
core::StatusOr<std::unique_ptr<GalleryStore>> OpenGalleryStore(
    std::string_view url, const std::filesystem::path& sqlite_path) {
  if (url.empty()) {
    PMF_ASSIGN_OR_RETURN(auto store, SqliteGalleryStore::Open(sqlite_path));
    return std::unique_ptr<GalleryStore>(std::move(store));
  }
  if (IsPostgresUrl(url)) {
    PMF_ASSIGN_OR_RETURN(auto store, PostgresGalleryStore::Open(std::string(url)));
    return std::unique_ptr<GalleryStore>(std::move(store));
  }
  return absl::InvalidArgumentError(
      absl::StrCat("store url \"", RedactStoreUrl(url),
                   "\" is neither empty (SQLite in the data dir) nor a PostgreSQL URL "
                   "(postgresql://user@host:port/db) or key=value connection string"));
}

}  // namespace pmf::face_gallery
