# stimuli (layer 5): one target per subfolder, each declared by the subfolder's own
# CMakeLists.txt (gl < render; audio; av; set on top of them).
foreach(sub gl render audio av set)
  add_subdirectory(${sub})
endforeach()
