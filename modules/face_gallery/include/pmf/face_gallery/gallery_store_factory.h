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

namespace pmf::face_gallery {

// Empty `url`: SqliteGalleryStore::Open(sqlite_path). postgresql:// or
// postgres:// URIs and key=value conninfo strings: PostgresGalleryStore.
// Anything else is InvalidArgument.
core::StatusOr<std::unique_ptr<GalleryStore>> OpenGalleryStore(
    std::string_view url, const std::filesystem::path& sqlite_path);

// True for a string OpenGalleryStore gives to PostgreSQL.
bool IsPostgresUrl(std::string_view url);

// `url` without its password, for logs and messages: the userinfo password
// and a password= query parameter of a URI, the password=... pair of a
// key=value string. Everything else as written.
std::string RedactStoreUrl(std::string_view url);

}  // namespace pmf::face_gallery
