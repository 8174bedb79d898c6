// Linked into identity_test: its gallery tests run over SQLite.
#include "test_stores.h"

namespace pmf::face_gallery::testing {
const bool kPostgresByDefault = false;
}  // namespace pmf::face_gallery::testing
