# The persistent face gallery (reference.md 3.6): identities and their dlib
# face descriptors in one SQLite file, matched in memory.
pmf_add_module(NAME face_gallery
  SRCS src/embedding.cc src/identity.cc src/sqlite_gallery_store.cc src/gallery.cc
       src/frame_assignment.cc src/gallery_follower.cc src/gallery_store_factory.cc
  DEPS pmf::core
  PRIVATE_DEPS SQLite::SQLite3 absl::strings absl::str_format)
