// The store a URL names (the server's store.url).
#pragma once

#include <filesystem>
#include <memory>
#include <string_view>

#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery_store.h"

namespace pmf::face_gallery {

// Empty url: SqliteGalleryStore at sqlite_path. InvalidArgument otherwise
// until the PostgreSQL store lands (lead placeholder; pgstore replaces it).
core::StatusOr<std::unique_ptr<GalleryStore>> OpenGalleryStore(
    std::string_view url, const std::filesystem::path& sqlite_path);

}  // namespace pmf::face_gallery
