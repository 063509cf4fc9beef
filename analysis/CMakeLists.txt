# The analysis layer needs only core (ARCHITECTURE.md): no GL, no video, no server.
plavis_add_library(NAME analysis
  SOURCES
    bootstrap.cc
    comparison.cc
    confusion.cc
    features.cc
    hclust.cc
    json_text.cc
    log_cells.cc
    log_groups.cc
    log_header.cc
    log_rows.cc
    measures.cc
    number_text.cc
    order_statistics.cc
    pairing.cc
    participant_trials.cc
    participants.cc
    plot_axes.cc
    plot_box.cc
    plot_dendrogram.cc
    plot_dot.cc
    plot_heatmap.cc
    plot_line.cc
    plot_scatter.cc
    plot_svg.cc
    report.cc
    report_tests.cc
    response_log.cc
    stat_tests.cc
    summary.cc
    summary_sections.cc
    synthetic_log.cc
  DEPS plavis::core Eigen3::Eigen Boost::headers)
