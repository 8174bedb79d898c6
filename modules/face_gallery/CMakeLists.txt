# The persistent face gallery (reference.md 3.6): identities and their dlib
# face descriptors, matched in memory, kept by a GalleryStore: one SQLite file
# (the embedded default) or a PostgreSQL database a fleet shares (issue 22,
# libpq: binary results, LISTEN/NOTIFY).
pkg_check_modules(LIBPQ REQUIRED IMPORTED_TARGET libpq)
pmf_add_module(NAME face_gallery
  SRCS src/embedding.cc src/identity.cc src/sqlite_gallery_store.cc src/gallery.cc
       src/frame_assignment.cc src/gallery_follower.cc src/gallery_store_factory.cc
       src/postgres_gallery_store.cc
       src/embedding_matrix.cc src/embedding_scan.cc
  DEPS pmf::core pmf::postgres
  PRIVATE_DEPS SQLite::SQLite3 PkgConfig::LIBPQ absl::strings absl::str_format)
