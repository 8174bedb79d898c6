// The server's data dir (--data-dir): what lives there, keeping it private,
// one server at a time, and erasing it (pmf-server --wipe).
//
//   <data-dir>/faces.db (+ -wal, -shm)  face gallery: names, embeddings, thumbnails
//   <data-dir>/targets/                 PersonFollowing target models
//   <data-dir>/.lock                    held (flock) by the server using the dir
#pragma once

#include <filesystem>
#include <utility>
#include <vector>

#include "pmf/core/status.h"
#include "pmf/face_gallery/gallery.h"
#include "server/store_config.h"

namespace pmf::server {

// Where the gallery is: its configured path, else <data-dir>/faces.db.
std::filesystem::path GalleryPath(const std::filesystem::path& data_dir,
                                  const face_gallery::GalleryConfig& gallery);
std::filesystem::path TargetsDir(const std::filesystem::path& data_dir);

// Creates the dir when missing and makes it its owner's only (0700): it holds
// biometric data. FAILED_PRECONDITION saying why when it cannot.
core::Status EnsurePrivateDir(const std::filesystem::path& dir);

// An exclusive lock on <dir>/.lock for as long as the object lives: a second
// server on the same dir would write the same gallery, and --wipe must not
// erase files a server has open. Released when the process dies, also by
// SIGKILL (flock).
class DataDirLock {
 public:
  // FAILED_PRECONDITION when another process (or another lock in this one)
  // holds it.
  static core::StatusOr<DataDirLock> Acquire(const std::filesystem::path& dir);
  DataDirLock(DataDirLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  DataDirLock& operator=(DataDirLock&& other) noexcept;
  DataDirLock(const DataDirLock&) = delete;
  DataDirLock& operator=(const DataDirLock&) = delete;
  ~DataDirLock();

 private:
  explicit DataDirLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

// Erases every biometric file the server keeps (the gallery with its WAL and
// shared-memory files, the target models): each is overwritten with zeros
// and synced before it is unlinked, so its bytes are not left in free blocks
// of the file system (best effort: a copy-on-write file system or an SSD's
// remapping may still hold old blocks). Takes the DataDirLock, so it fails
// with FAILED_PRECONDITION while a server uses the dir. Returns the files
// erased (none when there is no such dir).
// Erases every identity of the shared store (one transaction; the other
// servers drop theirs when the change reaches them) and what the database
// keeps of them outside its live tables (GalleryStore::EraseDeletedTraces),
// then every target model kept there.
// Unavailable while the database cannot be reached.
core::Status WipeSharedStore(const StoreConfig& store);

core::StatusOr<std::vector<std::filesystem::path>> WipeDataDir(
    const std::filesystem::path& data_dir, const face_gallery::GalleryConfig& gallery);

}  // namespace pmf::server
