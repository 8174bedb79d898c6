#include "pmf/face_gallery/gallery_store_factory.h"

#include "pmf/face_gallery/sqlite_gallery_store.h"

namespace pmf::face_gallery {

core::StatusOr<std::unique_ptr<GalleryStore>> OpenGalleryStore(
    std::string_view url, const std::filesystem::path& sqlite_path) {
  if (!url.empty()) return absl::InvalidArgumentError("store.url: no shared store in this build");
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<SqliteGalleryStore> store,
                       SqliteGalleryStore::Open(sqlite_path));
  return std::unique_ptr<GalleryStore>(std::move(store));
}

}  // namespace pmf::face_gallery
