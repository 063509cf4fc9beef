# tracker/model (layer 4); tracker/build, tracker/fit, tracker/eval (layer 5);
# tracker/appearance (layer 6); tracker/track (layer 7).
plavis_add_library(NAME tracker_model
  SOURCES
    model/camera.cc
    model/face_mesh.cc
    model/preview.cc
    model/shape_model.cc
    model/trajectory.cc
  DEPS plavis::core Eigen3::Eigen PNG::PNG)

plavis_add_library(NAME tracker_build
  SOURCES
    build/build_report.cc
    build/calibration.cc
    build/guided_pca.cc
    build/levenberg_marquardt.cc
    build/model_builder.cc
    build/rigid_fit.cc
    build/session_reader.cc
    build/triangulation.cc
    build/tsv_table.cc
  DEPS plavis::tracker_model plavis::analysis)

# tracker/fit: inverting the shape model on 3D points (the ground truth of section 4.1.2.1)
# and, later, tracking from video. It reuses tracker/build's Levenberg-Marquardt.
plavis_add_library(NAME tracker_fit
  SOURCES
    fit/ground_truth.cc
    fit/inversion.cc
  DEPS plavis::tracker_model plavis::tracker_build)

# tracker/eval: the objective evaluation of tracks against a ground truth (thesis chapter 4):
# 3D RMS errors, lip descriptors, acoustic centres, geometric confusion trees, the report.
plavis_add_library(NAME tracker_eval
  SOURCES
    eval/acoustic_centres.cc
    eval/evaluate_files.cc
    eval/evaluation.cc
    eval/evaluation_report.cc
    eval/geometric_trees.cc
    eval/lip_descriptors.cc
    eval/posture_error.cc
    eval/time_plot.cc
  DEPS plavis::tracker_model plavis::analysis plavis::corpora_labels)

# tracker/appearance: the appearance models of chapter 2 (texture space, Gaussian-derivative
# descriptors, robust regression, point selection) and the pieces the tracker calls per frame.
# Above tracker/build and tracker/fit (DLT calibration, triangulation, the model's inversion);
# OpenCV for colour planes, separable filters and image files.
# The texels' projection has AVX2 / AVX-512 clones (texture_space.cc): no fused multiply-add
# in them, so that they compute the baseline's values.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/appearance/texture_space.cc
  PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
plavis_add_library(NAME tracker_appearance
  SOURCES
    appearance/appearance_builder.cc
    appearance/appearance_figures.cc
    appearance/appearance_model.cc
    appearance/appearance_report.cc
    appearance/appearance_statistics.cc
    appearance/gaussian_filters.cc
    appearance/local_training.cc
    appearance/robust_regression.cc
    appearance/texture_space.cc
    appearance/texture_training.cc
    appearance/training_set.cc
  DEPS plavis::tracker_fit plavis::tracker_build plavis::tracker_model plavis::analysis
       opencv_core opencv_imgproc opencv_imgcodecs)

# tracker/track: tracking from video by analysis-by-synthesis (thesis chapter 3): the
# Nelder-Mead optimiser, the penalty and cost of eq. 3.9-3.10, the frame source (OpenCV:
# cv::VideoCapture with the FFmpeg backend, cv::imread for numbered images, colour conversion).
# The texture residual's loops (track/texture_residual.cc) are vectorised only when the
# compiler may evaluate both sides of a float select: -fno-trapping-math (floating-point
# exception flags are not observed); -ffp-contract=off keeps its AVX2 / AVX-512 clones free of
# fused multiply-adds. Every value stays the one plain IEEE arithmetic gives.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/track/texture_residual.cc
  PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
plavis_add_library(NAME tracker_track
  SOURCES
    track/frame_cost.cc
    track/frame_perturbation.cc
    track/frame_residuals.cc
    track/frame_source.cc
    track/local_least_squares.cc
    track/minpack_lm.cc
    track/nelder_mead.cc
    track/penalty.cc
    track/pose_prior.cc
    track/search_stages.cc
    track/texture_residual.cc
    track/track_video.cc
  DEPS plavis::tracker_appearance plavis::core Eigen3::Eigen
       opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio)
