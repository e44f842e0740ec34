# stemcut: the light front (version, help, params); stemcut-commands: the
# runner it execs for every other command. See main.cc.
file(RELATIVE_PATH runner_from_bindir "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_LIBEXECDIR}/stemcut")
add_executable(stemcut main.cc)
target_link_libraries(stemcut PRIVATE stemcut::cli_front stemcut::warnings)
target_compile_definitions(stemcut PRIVATE STEMCUT_RUNNER_FROM_BINDIR="${runner_from_bindir}")
target_link_options(stemcut PRIVATE LINKER:--as-needed)
# Place the executable at the top of the build tree: build/<preset>/stemcut,
# and the runner where the front looks for it in a build tree.
set_target_properties(stemcut PROPERTIES RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}")

add_executable(stemcut_commands runner_main.cc)
target_link_libraries(stemcut_commands PRIVATE stemcut::cli stemcut::warnings)
set_target_properties(stemcut_commands PROPERTIES OUTPUT_NAME stemcut-commands
                      RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/libexec/stemcut")
# The front execs the runner: building stemcut builds both.
add_dependencies(stemcut stemcut_commands)

