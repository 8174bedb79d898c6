// Which GalleryStore a server opens: store.url empty = the embedded SQLite
// file in the data dir, a PostgreSQL URL or conninfo = the fleet's shared
// database (issue 22).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery_store.h"
#include "pmf/postgres/conninfo.h"

namespace pmf::face_gallery {

// Empty `url`: SqliteGalleryStore::Open(sqlite_path). postgresql:// or
// postgres:// URIs and key=value conninfo strings: PostgresGalleryStore.
// Anything else is InvalidArgument.
core::StatusOr<std::unique_ptr<GalleryStore>> OpenGalleryStore(
    std::string_view url, const std::filesystem::path& sqlite_path);

// True for a string OpenGalleryStore gives to PostgreSQL (pg::IsPostgresUrl).
inline bool IsPostgresUrl(std::string_view url) { return pg::IsPostgresUrl(url); }

// `url` without its password, for logs and messages (pg::RedactUrl).
inline std::string RedactStoreUrl(std::string_view url) { return pg::RedactUrl(url); }

}  // namespace pmf::face_gallery
