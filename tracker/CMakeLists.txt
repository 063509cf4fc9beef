# tracker/model (layer 4) and tracker/build, tracker/fit, tracker/track, tracker/eval (layer 5).
file(GLOB PLAVIS_TRACKER_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/model/*.cc)
plavis_add_library(NAME tracker_model
  SOURCES ${PLAVIS_TRACKER_MODEL_SOURCES}
  DEPS plavis::core Eigen3::Eigen PNG::PNG)

file(GLOB PLAVIS_TRACKER_BUILD_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/build/*.cc)
if(PLAVIS_TRACKER_BUILD_SOURCES)
  plavis_add_library(NAME tracker_build
    SOURCES ${PLAVIS_TRACKER_BUILD_SOURCES}
    DEPS plavis::tracker_model plavis::analysis)
endif()

# tracker/fit: inverting the shape model on 3D points (the ground truth of section 4.1.2.1)
# and, later, tracking from video. It reuses tracker/build's Levenberg-Marquardt.
file(GLOB PLAVIS_TRACKER_FIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fit/*.cc)
if(PLAVIS_TRACKER_FIT_SOURCES)
  plavis_add_library(NAME tracker_fit
    SOURCES ${PLAVIS_TRACKER_FIT_SOURCES}
    DEPS plavis::tracker_model plavis::tracker_build)
endif()

# tracker/track: tracking from video by analysis-by-synthesis (thesis chapter 3): the
# Nelder-Mead optimiser, the penalty and cost of eq. 3.9-3.10, the frame source (OpenCV:
# cv::VideoCapture with the FFmpeg backend, cv::imread for numbered images, colour conversion).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio)
file(GLOB PLAVIS_TRACKER_TRACK_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/track/*.cc)
if(PLAVIS_TRACKER_TRACK_SOURCES)
  plavis_add_library(NAME tracker_track
    SOURCES ${PLAVIS_TRACKER_TRACK_SOURCES}
    DEPS plavis::core Eigen3::Eigen opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
  target_include_directories(plavis_tracker_track SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
endif()

# tracker/eval: the objective evaluation of tracks against a ground truth (thesis chapter 4):
# 3D RMS errors, lip descriptors, acoustic centres, geometric confusion trees, the report.
file(GLOB PLAVIS_TRACKER_EVAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/eval/*.cc)
if(PLAVIS_TRACKER_EVAL_SOURCES)
  plavis_add_library(NAME tracker_eval
    SOURCES ${PLAVIS_TRACKER_EVAL_SOURCES}
    DEPS plavis::tracker_model plavis::analysis plavis::corpora_labels)
endif()
