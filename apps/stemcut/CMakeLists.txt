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

# Man pages and bash completion, generated from the built binary's own help
# (scripts/gen_man_and_completion.py), so they cannot drift from it.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(stemcut_share_dir "${PROJECT_BINARY_DIR}/share")
set(stemcut_man_stamp "${stemcut_share_dir}/man-and-completion.stamp")
add_custom_command(
  OUTPUT "${stemcut_man_stamp}"
  COMMAND Python3::Interpreter "${PROJECT_SOURCE_DIR}/scripts/gen_man_and_completion.py"
          $<TARGET_FILE:stemcut> "${stemcut_share_dir}" "${PROJECT_VERSION}"
  COMMAND "${CMAKE_COMMAND}" -E touch "${stemcut_man_stamp}"
  DEPENDS stemcut stemcut_commands "${PROJECT_SOURCE_DIR}/scripts/gen_man_and_completion.py"
  COMMENT "Man pages and bash completion from stemcut's help"
  VERBATIM)
add_custom_target(stemcut_man_and_completion ALL DEPENDS "${stemcut_man_stamp}")
install(DIRECTORY "${stemcut_share_dir}/man/" DESTINATION "${CMAKE_INSTALL_MANDIR}")
install(FILES "${stemcut_share_dir}/bash-completion/stemcut"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/bash-completion/completions")
