// Linked into gallery_postgres_test: its gallery tests run over PostgreSQL.
#include "test_stores.h"

namespace pmf::face_gallery::testing {
const bool kPostgresByDefault = true;
}  // namespace pmf::face_gallery::testing
