# tracker/model (layer 4); tracker/build, tracker/fit, tracker/eval (layer 5);
# tracker/appearance (layer 6); tracker/track (layer 7).
file(GLOB PLAVIS_TRACKER_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cc)
plavis_add_library(NAME tracker_model
  SOURCES ${PLAVIS_TRACKER_MODEL_SOURCES}
  DEPS plavis::core Eigen3::Eigen PNG::PNG)

file(GLOB PLAVIS_TRACKER_BUILD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/build/*.cc)
plavis_add_library(NAME tracker_build
  SOURCES ${PLAVIS_TRACKER_BUILD_SOURCES}
  DEPS plavis::tracker_model plavis::analysis)

# tracker/fit: inverting the shape model on 3D points (the ground truth of section 4.1.2.1)
# and, later, tracking from video. It reuses tracker/build's Levenberg-Marquardt.
file(GLOB PLAVIS_TRACKER_FIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fit/*.cc)
plavis_add_library(NAME tracker_fit
  SOURCES ${PLAVIS_TRACKER_FIT_SOURCES}
  DEPS plavis::tracker_model plavis::tracker_build)

# tracker/eval: the objective evaluation of tracks against a ground truth (thesis chapter 4):
# 3D RMS errors, lip descriptors, acoustic centres, geometric confusion trees, the report.
file(GLOB PLAVIS_TRACKER_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/*.cc)
plavis_add_library(NAME tracker_eval
  SOURCES ${PLAVIS_TRACKER_EVAL_SOURCES}
  DEPS plavis::tracker_model plavis::analysis plavis::corpora_labels)

# tracker/appearance: the appearance models of chapter 2 (texture space, Gaussian-derivative
# descriptors, robust regression, point selection) and the pieces the tracker calls per frame.
# Above tracker/build and tracker/fit (DLT calibration, triangulation, the model's inversion);
# OpenCV for colour planes, separable filters and image files.
file(GLOB PLAVIS_TRACKER_APPEARANCE_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_CURRENT_SOURCE_DIR}/appearance/*.cc)
# The texels' projection has AVX2 / AVX-512 clones (texture_space.cc): no fused multiply-add
# in them, so that they compute the baseline's values.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/appearance/texture_space.cc
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
plavis_add_library(NAME tracker_appearance
  SOURCES ${PLAVIS_TRACKER_APPEARANCE_SOURCES}
  DEPS plavis::tracker_fit plavis::tracker_build plavis::tracker_model plavis::analysis
       opencv_core opencv_imgproc opencv_imgcodecs)

# tracker/track: tracking from video by analysis-by-synthesis (thesis chapter 3): the
# Nelder-Mead optimiser, the penalty and cost of eq. 3.9-3.10, the frame source (OpenCV:
# cv::VideoCapture with the FFmpeg backend, cv::imread for numbered images, colour conversion).
file(GLOB PLAVIS_TRACKER_TRACK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/track/*.cc)
# The texture residual's loops (track/texture_residual.cc) are vectorised only when the
# compiler may evaluate both sides of a float select: -fno-trapping-math (floating-point
# exception flags are not observed); -ffp-contract=off keeps its AVX2 / AVX-512 clones free of
# fused multiply-adds. Every value stays the one plain IEEE arithmetic gives.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/track/texture_residual.cc
  PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
plavis_add_library(NAME tracker_track
  SOURCES ${PLAVIS_TRACKER_TRACK_SOURCES}
  DEPS plavis::tracker_appearance plavis::core Eigen3::Eigen
       opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
