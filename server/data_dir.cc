#include "server/data_dir.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <string>
#include <system_error>
#include <utility>

#include <spdlog/spdlog.h>

#include "absl/strings/str_cat.h"
#include "pmf/face_gallery/gallery_store_factory.h"
#include "pmf/following/postgres_target_store.h"

namespace pmf::server {
namespace {

constexpr char kLockFile[] = ".lock";

std::string ErrnoText() { return std::strerror(errno); }

// Overwrites the whole file with zeros and syncs it.
core::Status ZeroFill(const std::filesystem::path& file) {
  const int fd = ::open(file.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot open ", file.string(), " to erase it: ", ErrnoText()));
  }
  std::error_code error;
  const std::uintmax_t size = std::filesystem::file_size(file, error);
  static constexpr std::array<char, 1 << 16> kZeros{};
  std::uintmax_t written = 0;
  bool ok = !error;
  while (ok && written < size) {
    const std::size_t chunk =
        static_cast<std::size_t>(std::min<std::uintmax_t>(kZeros.size(), size - written));
    const ssize_t n = ::write(fd, kZeros.data(), chunk);
    if (n < 0 && errno == EINTR) continue;
    ok = n > 0;
    if (ok) written += static_cast<std::uintmax_t>(n);
  }
  ok = ok && ::fsync(fd) == 0;
  const std::string why = ok ? "" : (error ? error.message() : ErrnoText());
  ::close(fd);
  if (!ok) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot overwrite ", file.string(), ": ", why));
  }
  return absl::OkStatus();
}

core::Status EraseFile(const std::filesystem::path& file) {
  PMF_RETURN_IF_ERROR(ZeroFill(file));
  std::error_code error;
  std::filesystem::remove(file, error);
  if (error) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot remove ", file.string(), ": ", error.message()));
  }
  return absl::OkStatus();
}

void SyncDir(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// The gallery file and the two SQLite keeps next to it in WAL mode.
std::vector<std::filesystem::path> GalleryFiles(const std::filesystem::path& gallery) {
  return {gallery, gallery.string() + "-wal", gallery.string() + "-shm",
          gallery.string() + "-journal"};
}

}  // namespace

std::filesystem::path GalleryPath(const std::filesystem::path& data_dir,
                                  const face_gallery::GalleryConfig& gallery) {
  return gallery.path.empty() ? data_dir / "faces.db" : gallery.path;
}

std::filesystem::path TargetsDir(const std::filesystem::path& data_dir) {
  return data_dir / "targets";
}

core::Status EnsurePrivateDir(const std::filesystem::path& dir) {
  if (dir.empty()) return absl::InvalidArgumentError("the data dir is not set");
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error || !std::filesystem::is_directory(dir)) {
    return absl::FailedPreconditionError(absl::StrCat("cannot create the data dir ", dir.string(),
                                                      ": ",
                                                      error ? error.message() : "not a directory"));
  }
  std::filesystem::permissions(dir, std::filesystem::perms::owner_all,
                               std::filesystem::perm_options::replace, error);
  if (error) {
    return absl::FailedPreconditionError(absl::StrCat("cannot make the data dir ", dir.string(),
                                                      " private (0700): ", error.message()));
  }
  return absl::OkStatus();
}

core::StatusOr<DataDirLock> DataDirLock::Acquire(const std::filesystem::path& dir) {
  const std::filesystem::path path = dir / kLockFile;
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0600);
  if (fd < 0) {
    return absl::FailedPreconditionError(
        absl::StrCat("cannot open the lock file ", path.string(), ": ", ErrnoText()));
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const bool held = errno == EWOULDBLOCK;
    const std::string why = ErrnoText();
    ::close(fd);
    return absl::FailedPreconditionError(
        held ? absl::StrCat("another pmf-server is using the data dir ", dir.string(),
                            " (it holds ", path.string(), "); stop it first")
             : absl::StrCat("cannot lock ", path.string(), ": ", why));
  }
  return DataDirLock(fd);
}

DataDirLock& DataDirLock::operator=(DataDirLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

DataDirLock::~DataDirLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the last descriptor releases the flock
}

core::Status WipeSharedStore(const StoreConfig& store) {
  PMF_RETURN_IF_ERROR(ExportStorePassword(store));
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<face_gallery::GalleryStore> shared,
                       face_gallery::OpenGalleryStore(store.url, {}));
  // Open succeeds with the database down (a server must start then); the
  // wipe must not claim success.
  PMF_RETURN_IF_ERROR(shared->Health());
  PMF_RETURN_IF_ERROR(shared->Wipe());
  PMF_RETURN_IF_ERROR(shared->EraseDeletedTraces());
  PMF_ASSIGN_OR_RETURN(std::unique_ptr<following::PostgresTargetStore> targets,
                       following::PostgresTargetStore::Open(store.url, {}));
  PMF_RETURN_IF_ERROR(targets->Wipe());
  spdlog::info("wiped every identity and target model of the shared store {}", shared->Describe());
  return absl::OkStatus();
}

core::StatusOr<std::vector<std::filesystem::path>> WipeDataDir(
    const std::filesystem::path& data_dir, const face_gallery::GalleryConfig& gallery) {
  std::error_code error;
  // No dir: nothing to erase (and nothing to create just to lock it).
  if (!std::filesystem::is_directory(data_dir, error)) return std::vector<std::filesystem::path>{};
  PMF_ASSIGN_OR_RETURN(const DataDirLock lock, DataDirLock::Acquire(data_dir));
  std::vector<std::filesystem::path> erased;
  const std::filesystem::path gallery_file = GalleryPath(data_dir, gallery);
  for (const std::filesystem::path& file : GalleryFiles(gallery_file)) {
    if (!std::filesystem::is_regular_file(file, error)) continue;
    PMF_RETURN_IF_ERROR(EraseFile(file));
    erased.push_back(file);
  }
  const std::filesystem::path targets = TargetsDir(data_dir);
  if (std::filesystem::is_directory(targets, error)) {
    // Listed first, erased after: the listing is not disturbed by removals.
    std::vector<std::filesystem::path> models;
    for (const auto& entry : std::filesystem::recursive_directory_iterator(targets, error)) {
      if (entry.is_regular_file(error)) models.push_back(entry.path());
    }
    for (const std::filesystem::path& file : models) {
      PMF_RETURN_IF_ERROR(EraseFile(file));
      erased.push_back(file);
    }
    std::filesystem::remove_all(targets, error);
  }
  SyncDir(gallery_file.parent_path());
  SyncDir(data_dir);
  return erased;
}

}  // namespace pmf::server
