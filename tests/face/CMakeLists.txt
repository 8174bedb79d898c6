# Geometry, config and quality-gate rules on hand-built inputs; the HOG and
# Haar detectors on synthetic images, the face mesh's crop and its way back
# (no model files needed).
pmf_add_test(NAME face_unit_test
  SRCS face_detector_test.cc keypoint_face_detector_test.cc face_quality_test.cc face_mesh_crop_test.cc
  DEPS pmf::face)

# The real dlib models on real photos (needs scripts/setup): dlib's johns
# chips, face-api's sample1.jpg through the pose stage and each detector.
pmf_add_test(NAME face_models_test
  SRCS face_embedder_test.cc face_detectors_photo_test.cc face_quality_measure_test.cc
  DEPS pmf::face pmf::pose opencv_imgcodecs opencv_imgproc
  LABELS model)

# The face mesh on XNNPACK against its ONNX file through OpenCV dnn, on the
# crops the head orientation stage cuts in real photos (needs scripts/setup).
pmf_add_test(NAME face_mesh_xnnpack_test
  SRCS face_mesh_xnnpack_test.cc
  DEPS pmf::face pmf::pose pmf::social opencv_imgcodecs
  LABELS model)
