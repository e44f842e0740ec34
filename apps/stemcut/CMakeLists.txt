add_executable(stemcut main.cc)
target_link_libraries(stemcut PRIVATE stemcut::cli stemcut::warnings)
# Place the executable at the top of the build tree: build/<preset>/stemcut.
set_target_properties(stemcut PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")
