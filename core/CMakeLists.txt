plavis_add_library(NAME core
  SOURCES error.cc json.cc json_fields.cc text.cc line_reader.cc atomic_output.cc progress.cc image.cc
  DEPS nlohmann_json::nlohmann_json PNG::PNG)
