# Faces (reference.md 3.6): where the face is (pose head keypoints, dlib HOG,
# dlib CNN, OpenCV Haar), dlib's 5-point landmarks and ResNet 128-D embedding,
# MediaPipe's 468-point face mesh (head orientation, social/head_orientation.h),
# and the quality gate in front of the gallery.
pmf_add_module(NAME face
  SRCS src/face_detector.cc src/keypoint_face_detector.cc src/dlib_face_detectors.cc
       src/haar_face_detector.cc src/face_mesh.cc src/face_mesh_opencv.cc src/face_embedder.cc src/resnet_flat_model.cc src/face_quality.cc src/dlib_image.cc
  DEPS pmf::core pmf::nn opencv_imgproc opencv_dnn
  PRIVATE_DEPS dlib::dlib opencv_objdetect)
