# Layers, lowest first; each depends only on layers above it in this list.
# ARCHITECTURE.md draws the same graph.
add_subdirectory(params)    # freestanding parameter schema, blob codec, CRC-32, hard limits
add_subdirectory(controller)  # freestanding controller: state machine, HAL, parameter storage, serial link
add_subdirectory(plant)     # freestanding plant model of the harvester and the HAL over it
add_subdirectory(core)      # vocabulary, errors, CSV reading, atomic writes, output tables
add_subdirectory(paramio)   # the three parameter-file forms: read, write, describe (light: no solver)
add_subdirectory(stats)     # descriptive statistics, t/F distributions, regression, ANOVA
add_subdirectory(models)    # C_p(D) model library (header-only templates)
add_subdirectory(fit)       # weighted nonlinear least squares over Ceres (generic)
add_subdirectory(trials)    # trial and summary tables: parse, validate, derive
add_subdirectory(analysis)  # tabulate, lateral-speed analysis
add_subdirectory(optimum)   # C_p(D) fits, model ranking, D* with intervals
add_subdirectory(tune)      # optics, robust lens placement (NLopt), cut-time model, parameter files
add_subdirectory(plot)      # figures (PLplot): SVG and PNG, deterministic
add_subdirectory(video)     # video decoding with timestamps, event timing, review, accuracy
add_subdirectory(localize)  # fruit localization: camera files, rig, windows, palette colour test, exact clustering
add_subdirectory(synth)     # seeded synthetic studies and trial videos
add_subdirectory(study)     # stemcut run: manifest, pipeline, reproducible report
add_subdirectory(sim)       # stemcut sim: scenes through the controller and the plant model
add_subdirectory(device)    # host end of the serial link: serial port, request/reply client
add_subdirectory(cli)       # subcommand table and argument parsing
