pmf_add_test(NAME pipeline_unit_test
  SRCS pipeline_config_test.cc stream_memory_test.cc
  DEPS pmf::pipeline)

pmf_add_test(NAME pipeline_model_test
  SRCS pipeline_test.cc pipeline_concurrency_test.cc
  DEPS pmf::pipeline opencv_imgcodecs opencv_imgproc opencv_videoio
  LABELS model)

# Posture and shirt colours of people in real photos (labels/people.txt).
pmf_add_test(NAME pipeline_people_test
  SRCS people_photos_test.cc people_labels.cc
  DEPS pmf::pipeline opencv_imgcodecs opencv_videoio
  LABELS model)
target_compile_definitions(pipeline_people_test PRIVATE
  PMF_PEOPLE_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/people.txt")

# The pose network's int8 precision against float32 on the same photos
# (docs/pose-precision.md): people, postures, keypoints per type.
pmf_add_test(NAME pipeline_pose_precision_test
  SRCS pose_precision_photos_test.cc people_labels.cc
  DEPS pmf::pipeline opencv_imgcodecs opencv_videoio
  LABELS model)
target_compile_definitions(pipeline_pose_precision_test PRIVATE
  PMF_PEOPLE_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/people.txt")

# Attention of people in real photos (labels/attention.txt).
pmf_add_test(NAME pipeline_attention_test
  SRCS attention_photos_test.cc
  DEPS pmf::pipeline opencv_imgcodecs
  LABELS model)
target_compile_definitions(pipeline_attention_test PRIVATE
  PMF_ATTENTION_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/attention.txt")

# Where heads point in real photos (labels/head_orientation.txt), face mesh.
pmf_add_test(NAME pipeline_head_orientation_test
  SRCS head_orientation_photos_test.cc
  DEPS pmf::pipeline opencv_imgcodecs
  LABELS model)
target_compile_definitions(pipeline_head_orientation_test PRIVATE
  PMF_HEAD_ORIENTATION_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/head_orientation.txt")

# Auto-learned face identities over real group photos (labels/faces.txt).
pmf_add_test(NAME pipeline_face_identity_test
  SRCS face_identity_photos_test.cc
  DEPS pmf::pipeline opencv_imgcodecs
  LABELS model)
target_compile_definitions(pipeline_face_identity_test PRIVATE
  PMF_FACE_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/faces.txt")

# Shirt and trouser colours in photos the colour stage was not tuned on
# (labels/clothing_unseen.txt), both halves printed.
pmf_add_test(NAME pipeline_clothing_unseen_test
  SRCS clothing_unseen_photos_test.cc people_labels.cc
  DEPS pmf::pipeline opencv_imgcodecs opencv_videoio
  LABELS model)
target_compile_definitions(pipeline_clothing_unseen_test PRIVATE
  PMF_CLOTHING_LABELS="${CMAKE_CURRENT_SOURCE_DIR}/labels/clothing_unseen.txt")

# People found on vtest.avi's labelled frames (tools/labels/vtest_people.txt),
# scored by tools/people_found.h as pmf-eval-people scores them.
pmf_add_test(NAME pipeline_people_found_test
  SRCS people_found_test.cc
  DEPS pmf::pipeline pmf_people_found_eval
  LABELS model)
target_compile_definitions(pipeline_people_found_test PRIVATE
  PMF_PEOPLE_FOUND_LABELS="${PROJECT_SOURCE_DIR}/tools/labels/vtest_people.txt")
