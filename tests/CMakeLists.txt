find_package(GTest REQUIRED)
include(GoogleTest)

# stemcut_add_test(NAME <name> SOURCES ... DEPS ... [LABELS ...]): one
# GoogleTest binary, each of its tests registered with CTest (with the labels).
# Label "statistical": properties over many seeded studies, run by the release
# test preset and left out of the sanitizer preset (minutes there, and no code
# path the other tests miss).
function(stemcut_add_test)
  cmake_parse_arguments(ARG "" "NAME" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${ARG_NAME} ${ARG_SOURCES})
  target_link_libraries(${ARG_NAME} PRIVATE ${ARG_DEPS} GTest::gtest_main GTest::gmock
                                            stemcut::warnings)
  target_compile_definitions(${ARG_NAME} PRIVATE STEMCUT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                 STEMCUT_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
  target_include_directories(${ARG_NAME} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  if(ARG_LABELS)
    gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${ARG_LABELS}")
  else()
    gtest_discover_tests(${ARG_NAME} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# stemcut_add_script_test(NAME <name> TIMEOUT <s> PASS <text> COMMAND ...): a
# test run by a script, which passes only when its output holds <text> (a
# regular expression: the script's own PASS line, so that a script that ends
# early without failing is not a pass).
function(stemcut_add_script_test)
  cmake_parse_arguments(ARG "" "NAME;TIMEOUT;PASS" "COMMAND" ${ARGN})
  add_test(NAME ${ARG_NAME} COMMAND ${ARG_COMMAND})
  set_tests_properties(${ARG_NAME} PROPERTIES TIMEOUT ${ARG_TIMEOUT} PASS_REGULAR_EXPRESSION "${ARG_PASS}")
endfunction()

stemcut_add_test(NAME core_test SOURCES core/number_test.cc core/csv_test.cc
                 core/atomic_file_test.cc core/output_table_test.cc core/random_test.cc DEPS stemcut::core)
stemcut_add_test(NAME stats_test SOURCES stats/stats_test.cc DEPS stemcut::stats)
stemcut_add_test(NAME models_test SOURCES models/models_test.cc DEPS stemcut::models)
stemcut_add_test(NAME trials_test SOURCES trials/table_reader_test.cc DEPS stemcut::trials)
stemcut_add_test(NAME analysis_test SOURCES analysis/tabulate_test.cc analysis/lateral_test.cc
                 DEPS stemcut::analysis stemcut::synth)
stemcut_add_test(NAME synth_test SOURCES synth/synth_test.cc DEPS stemcut::synth stemcut::analysis)
stemcut_add_test(NAME cli_test SOURCES cli/cli_test.cc cli/bad_input_test.cc cli/time_command_test.cc cli/device_command_test.cc cli/params_value_test.cc
                 cli/localize_command_test.cc cli/reliability_test.cc
                 DEPS stemcut::cli)
# lib/device over a pseudo-terminal, the controller's machine at the far end.
stemcut_add_test(NAME device_test SOURCES device/link_client_pty_test.cc
                 DEPS stemcut::device stemcut::plant stemcut::paramio)

# The real executable, end to end.
add_test(NAME stemcut.version COMMAND stemcut --version)
set_tests_properties(stemcut.version PROPERTIES PASS_REGULAR_EXPRESSION
                                                "^stemcut ${PROJECT_VERSION} \\(commit ([0-9a-f]+|unknown)\\)")
add_test(NAME stemcut.unknown_command COMMAND stemcut tabluate)
set_tests_properties(stemcut.unknown_command PROPERTIES WILL_FAIL TRUE)
add_test(NAME stemcut.paper_table2_json
         COMMAND stemcut tabulate ${PROJECT_SOURCE_DIR}/data/paper/table2_spot_coarse.csv --format json)
set_tests_properties(stemcut.paper_table2_json PROPERTIES PASS_REGULAR_EXPRESSION
                                                          "\"pierce_constant_mm2_s\": 1.72")

# cmake --install, then a separate project (not with sanitizers: the consumer
# is built without them) that find_package(stemcut)s it.
if(NOT STEMCUT_SANITIZE)
add_test(
  NAME stemcut.install_and_find_package
  COMMAND
    ${CMAKE_COMMAND} -DSTEMCUT_BINARY_DIR=${PROJECT_BINARY_DIR}
    -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/install_consumer
    -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_check -DGENERATOR=${CMAKE_GENERATOR}
    -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/check_install.cmake)
set_tests_properties(stemcut.install_and_find_package PROPERTIES TIMEOUT 300)
# cpack -G DEB, unpacked into a scratch root; the installed stemcut runs the
# shipped paper study from another directory.
add_test(NAME stemcut.deb_install
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/check_deb.sh ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/deb_check ${PROJECT_SOURCE_DIR})
set_tests_properties(stemcut.deb_install PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
endif()
# Ceres stays inside lib/fit: no library source above it pulls in a Ceres
# header (asked of the compiler, with each file's own command).
add_test(NAME architecture.ceres_boundary
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/architecture/ceres_boundary.py ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR})
# Every tracked C++ file is as clang-format and .clang-format write it
# (scripts/format.sh formats the tree; --check changes nothing).
add_test(NAME architecture.format COMMAND /bin/bash ${PROJECT_SOURCE_DIR}/scripts/format.sh --check)
# docs/your-own-study.md, every command block run in order in a scratch directory.
add_test(NAME docs.walkthrough
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/docs/walkthrough_test.sh $<TARGET_FILE:stemcut>
                 ${PROJECT_SOURCE_DIR}/docs/your-own-study.md ${CMAKE_CURRENT_BINARY_DIR}/walkthrough)
set_tests_properties(docs.walkthrough PROPERTIES TIMEOUT 600)
# The man pages and bash completion the build generated, against the binary.
add_test(NAME stemcut.man_and_completion
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/cli/man_and_completion_test.py $<TARGET_FILE:stemcut>
                 ${PROJECT_BINARY_DIR}/share)

stemcut_add_test(NAME fit_test SOURCES fit/nist.cc fit/nist_test.cc fit/solver_test.cc fit/profile_test.cc
                 DEPS stemcut::fit fmt::fmt)
stemcut_add_test(NAME optimum_statistics_test SOURCES optimum/coverage_test.cc optimum/statistics_test.cc
                 optimum/quoted_coverage_test.cc optimum/plan_test.cc
                 DEPS stemcut::optimum stemcut::synth LABELS statistical)
stemcut_add_test(NAME optimum_test SOURCES optimum/cp_fit_test.cc optimum/honest_optimum_test.cc
                 DEPS stemcut::optimum stemcut::synth)
stemcut_add_test(NAME params_test SOURCES params/schema_test.cc DEPS stemcut::params)
stemcut_add_test(NAME paramio_test SOURCES paramio/param_files_test.cc DEPS stemcut::paramio)
stemcut_add_test(NAME tune_test SOURCES tune/tune_test.cc DEPS stemcut::tune)
stemcut_add_test(NAME video_test SOURCES video/reader_test.cc video/timing_test.cc video/checks_test.cc video/sequence_test.cc video/step_test.cc
                 DEPS stemcut::video stemcut::synth)
# The sharded timing recipe of docs/timing.md, through GNU parallel.
stemcut_add_script_test(NAME video.parallel_recipe TIMEOUT 120 PASS "parallel recipe: 3 shards merged to the unsharded document"
                        COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/video/parallel_recipe.sh $<TARGET_FILE:stemcut>
                        ${CMAKE_CURRENT_BINARY_DIR}/parallel_recipe)
# Damaged copies of clean videos in every container (truncated, bit flips,
# empty, header only, absurd sizes and time bases, timestamps backwards)
# timed in one batch with the clean ones.
stemcut_add_script_test(NAME video.corrupt_videos TIMEOUT 300 PASS "PASS: every corrupt file refused in one line or timed"
                        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/video/corrupt_videos.py $<TARGET_FILE:stemcut>
                        ${CMAKE_CURRENT_BINARY_DIR}/corrupt_videos)
stemcut_add_test(NAME study_test SOURCES study/study_test.cc study/localize_stage_test.cc study/data_checks_test.cc
                 DEPS stemcut::study stemcut::synth stemcut::sim)
# The independent scene generator (tests/video/independent, written from
# docs/timing.md alone): a small set from a tuning seed, timed with automatic
# and with given regions, each scored against its own truth.
add_test(NAME video.independent_scenes
         COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/video/independent/run_heldout.sh $<TARGET_FILE:stemcut>
                 ${CMAKE_CURRENT_BINARY_DIR}/independent_scenes 1 12 --small)
set_tests_properties(video.independent_scenes PROPERTIES TIMEOUT 300
                     ENVIRONMENT "SCORE_ARGS=--min-within1 0.95 --max-beyond2 0 --max-false 0")
# A recording of five laser cycles split into five timed trials.
stemcut_add_script_test(NAME video.split_trials TIMEOUT 120 PASS "PASS: 5 trials split from one recording"
                        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/video/split_trials.py $<TARGET_FILE:stemcut>
                        ${CMAKE_CURRENT_BINARY_DIR}/split_trials)
# A study's tables name trials of a recording (recording.mp4#k): joined,
# corrected, excluded and reported, and each mistake an exit 2.
stemcut_add_script_test(NAME study.recording_trials TIMEOUT 300 PASS "PASS: a study's tables name the trials of a recording"
                        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study/recording_trials.py $<TARGET_FILE:stemcut>
                        ${PROJECT_SOURCE_DIR}/data ${CMAKE_CURRENT_BINARY_DIR}/recording_trials)
# Light from the fruit's fall is no pierce; the faint pierce before it is
# found (independent scene 114/2).
stemcut_add_script_test(NAME video.pierce_lit_by_the_fall TIMEOUT 120 PASS "PASS: the fall's light is no pierce"
                        COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/video/pierce_lit_by_the_fall.sh $<TARGET_FILE:stemcut>
                        ${CMAKE_CURRENT_BINARY_DIR}/pierce_lit_by_the_fall)
# Scenes of the independent generator once timed wrong (exit light beside
# the glow's halo, cells lit by the fruit's fall), automatic and given regions.
stemcut_add_script_test(NAME video.scene_regressions TIMEOUT 180 PASS "PASS: [0-9]+ scenes once timed wrong"
                        COMMAND /bin/bash ${CMAKE_CURRENT_SOURCE_DIR}/video/scene_regressions.sh $<TARGET_FILE:stemcut>
                        ${CMAKE_CURRENT_BINARY_DIR}/scene_regressions)
# Windowed decoding of a recording (a skim, then every frame around each
# cycle) writes the document of a whole decode, in MP4, Matroska and MPEG-TS.
stemcut_add_script_test(NAME video.windowed_recording TIMEOUT 120 PASS "PASS: windowed decoding gives the trials of a whole decode"
                        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/video/windowed_recording.py $<TARGET_FILE:stemcut>
                        ${CMAKE_CURRENT_BINARY_DIR}/windowed_recording)
# The review page's correction round trip, driven in headless Chromium with
# real key presses and clicks; the exported CSV is read back by stemcut time.
stemcut_add_script_test(NAME video.review_page_browser TIMEOUT 120 PASS "PASS: review page round trip"
                        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/video/review_page_browser.py $<TARGET_FILE:stemcut>
                        ${PROJECT_SOURCE_DIR}/data/videos ${CMAKE_CURRENT_BINARY_DIR}/review_page_browser)
stemcut_add_script_test(NAME video.review_page_browser_split TIMEOUT 120 PASS "PASS: review page round trip of a split recording"
                        COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/video/review_page_browser.py $<TARGET_FILE:stemcut>
                        ${PROJECT_SOURCE_DIR}/data/videos ${CMAKE_CURRENT_BINARY_DIR}/review_page_browser_split --split)
stemcut_add_test(NAME plot_test SOURCES plot/figure_test.cc DEPS stemcut::plot stemcut::core)
stemcut_add_test(NAME browser_test SOURCES study/browser_test.cc DEPS stemcut::core PNG::PNG)
# Each shipped report's first screen at 1280x800 in Chromium: the Summary
# block within it, with D*, C*, the lens distance and the on-time limit; the
# screenshot is kept under tests/artifacts/.
foreach(study paper synthetic)
  add_test(NAME report.first_screen_${study}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study/first_screen.py
                   ${PROJECT_SOURCE_DIR}/reports/${study}/index.html
                   ${CMAKE_CURRENT_BINARY_DIR}/artifacts/first_screen_${study}.png)
  set_tests_properties(report.first_screen_${study} PROPERTIES TIMEOUT 120)
  # Every figure as Chromium draws it: one visible glyph per data point (the
  # count read from the figure's input tables), legends inside their plot
  # area with no point under them, no shared id.
  add_test(NAME report.figures_${study}
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study/figures_in_browser.py
                   ${PROJECT_SOURCE_DIR}/reports/${study} ${PROJECT_SOURCE_DIR}/fits/${study})
  set_tests_properties(report.figures_${study} PROPERTIES TIMEOUT 120)
endforeach()
# The figure checker reports a missing point, a legend out of place and a
# shared id when the page is broken in the browser.
add_test(NAME report.figures_checker_catches
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study/figures_in_browser.py
                 ${PROJECT_SOURCE_DIR}/reports/paper ${PROJECT_SOURCE_DIR}/fits/paper --tamper)
set_tests_properties(report.figures_checker_catches PROPERTIES TIMEOUT 120)
stemcut_add_test(NAME controller_test SOURCES controller/param_store_test.cc controller/controller_test.cc
                 controller/link_test.cc
                 DEPS stemcut::controller)
stemcut_add_test(NAME machine_test SOURCES controller/machine_test.cc controller/safety_walk_test.cc DEPS stemcut::plant)
stemcut_add_test(NAME sim_test SOURCES sim/sim_test.cc DEPS stemcut::sim)
stemcut_add_test(NAME localize_test SOURCES localize/cluster_test.cc localize/cloud_io_test.cc localize/rig_test.cc
                 localize/localize_test.cc DEPS stemcut::localize stemcut::synth stemcut::sim)

# stemcut sim end to end: the shipped scene, and an injected fault.
add_test(NAME stemcut.sim_shipped_scene COMMAND stemcut sim ${PROJECT_SOURCE_DIR}/data/sim/scene.yaml)
set_tests_properties(stemcut.sim_shipped_scene PROPERTIES PASS_REGULAR_EXPRESSION
                     "11/11 harvested, mean cycle [0-9.]+ s.*ended idle, laser off; safety invariants held")
add_test(NAME stemcut.sim_estop_mid_cut
         COMMAND stemcut sim ${PROJECT_SOURCE_DIR}/data/sim/scene.yaml --fault estop_mid_cut --fault-fruit 4)
set_tests_properties(stemcut.sim_estop_mid_cut PROPERTIES PASS_REGULAR_EXPRESSION
                     "3/11 harvested.*ended in alarm 2 \\(interlock or e-stop chain open\\), laser off")

# The firmware under QEMU (lm3s6965evb), when the firmware is built.
if(STEMCUT_FIRMWARE_ENABLED)
  find_program(STEMCUT_QEMU qemu-system-arm)
  if(NOT STEMCUT_QEMU AND STEMCUT_FIRMWARE STREQUAL "ON")
    message(FATAL_ERROR "STEMCUT_FIRMWARE=ON but qemu-system-arm was not found (scripts/setup.sh installs it)")
  endif()
  if(STEMCUT_QEMU)
    add_test(NAME firmware.qemu_harvest
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/qemu_harvest.sh ${STEMCUT_QEMU}
                     ${STEMCUT_FIRMWARE_DIR}/stemcut-fw-harvest.elf $<TARGET_FILE:stemcut>
                     ${PROJECT_SOURCE_DIR}/data/sim/scene.yaml ${CMAKE_CURRENT_BINARY_DIR}/qemu_harvest)
    add_test(NAME firmware.qemu_push
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/qemu_push.sh ${STEMCUT_QEMU}
                     ${STEMCUT_FIRMWARE_DIR}/stemcut-fw-serve.elf $<TARGET_FILE:stemcut> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/qemu_push)
    add_test(NAME firmware.qemu_watchdog
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/qemu_watchdog.sh ${STEMCUT_QEMU}
                     ${STEMCUT_FIRMWARE_DIR}/stemcut-fw.elf ${STEMCUT_FIRMWARE_DIR}/stemcut-fw-nofeed.elf
                     $<TARGET_FILE:stemcut> ${CMAKE_CURRENT_BINARY_DIR}/qemu_watchdog)
    add_test(NAME firmware.qemu_link_harvest
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/qemu_link_harvest.sh ${STEMCUT_QEMU}
                     ${STEMCUT_FIRMWARE_DIR}/stemcut-fw-serve.elf $<TARGET_FILE:stemcut>
                     ${PROJECT_SOURCE_DIR}/data/sim/scene.yaml ${CMAKE_CURRENT_BINARY_DIR}/qemu_link_harvest)
    add_test(NAME firmware.qemu_localized_harvest
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/firmware/qemu_localized_harvest.sh ${STEMCUT_QEMU}
                     ${STEMCUT_FIRMWARE_DIR}/stemcut-fw-serve.elf $<TARGET_FILE:stemcut> ${PROJECT_SOURCE_DIR}
                     ${CMAKE_CURRENT_BINARY_DIR}/qemu_localized_harvest)
    # The independent link client and safety checker (written from
    # docs/link-protocol.md and docs/firmware.md alone): stop bursts during a
    # cut and a randomised session against the serve image, judged from the
    # plant's trace. One fixed seed here (the one whose session once drew a
    # "broken" header that the schema had made valid); bench/oracle_soak.sh
    # runs many.
    add_test(NAME firmware.qemu_oracle
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/firmware/qemu_oracle.sh ${STEMCUT_QEMU}
                     ${STEMCUT_FIRMWARE_DIR}/stemcut-fw-serve.elf ${PROJECT_SOURCE_DIR}/data/sim/scene.yaml
                     ${CMAKE_CURRENT_BINARY_DIR}/qemu_oracle --seconds 20 --seed 56232)
    set_tests_properties(firmware.qemu_harvest firmware.qemu_push firmware.qemu_watchdog firmware.qemu_link_harvest
                         firmware.qemu_localized_harvest firmware.qemu_oracle PROPERTIES TIMEOUT 180)
    # The checker's session runs in real time against a host that waits on
    # its replies: a QEMU starved of the CPU by the test beside it loses
    # SysTick interrupts and the session's waits run out, so it runs alone.
    set_tests_properties(firmware.qemu_oracle PROPERTIES RUN_SERIAL TRUE)
  endif()
  add_test(NAME firmware.link_client_selftest
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/firmware/link_client.py --self-test)
endif()

# The serial link's fuzz target, replayed over its seed corpus and random
# inputs (bench/fuzz_link.sh runs it under libFuzzer).
add_executable(link_fuzz_replay fuzz/link_fuzz.cc fuzz/link_fuzz_replay.cc)
target_link_libraries(link_fuzz_replay PRIVATE stemcut::plant stemcut::warnings)
add_test(NAME link_fuzz_replay COMMAND link_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus 20000)
set_tests_properties(link_fuzz_replay PROPERTIES PASS_REGULAR_EXPRESSION "4 corpus files and 20000 random inputs, no violation")
# The input readers' fuzz target (tables, the three parameter forms, manifests,
# timing configs), replayed over its seed corpus and mutations of it.
add_executable(parsers_fuzz_replay fuzz/parsers_fuzz.cc fuzz/parsers_fuzz_replay.cc)
target_link_libraries(parsers_fuzz_replay PRIVATE stemcut::study stemcut::sim stemcut::warnings)
add_test(NAME parsers_fuzz_replay COMMAND parsers_fuzz_replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/parsers_corpus 8000)
set_tests_properties(parsers_fuzz_replay PROPERTIES
                     PASS_REGULAR_EXPRESSION "21 corpus files and 8000 mutations, every input read or refused")
# The same target under libFuzzer (bench/fuzz_parsers.sh configures a clang
# build with -fsanitize=fuzzer-no-link on every library and this ON).
option(STEMCUT_LIBFUZZER "Build parsers_fuzz, the input readers' libFuzzer target (clang only)" OFF)
if(STEMCUT_LIBFUZZER)
  add_executable(parsers_fuzz fuzz/parsers_fuzz.cc)
  target_link_libraries(parsers_fuzz PRIVATE stemcut::study stemcut::sim)
  target_link_options(parsers_fuzz PRIVATE -fsanitize=fuzzer)
endif()

# kill -9 during stemcut run: the previous outputs or the new ones, never a
# mix (timed against whole runs, so only in the optimised build).
if(NOT STEMCUT_SANITIZE)
  add_test(NAME study.run_killed_at_any_moment
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/study/run_kill_test.sh $<TARGET_FILE:stemcut> ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/run_kill)
  set_tests_properties(study.run_killed_at_any_moment PROPERTIES TIMEOUT 300)
endif()

# The documentation's tables against the code's.
stemcut_add_test(NAME docs_test SOURCES docs/docs_test.cc DEPS stemcut::controller stemcut::core stemcut::video stemcut::study stemcut::sim)
