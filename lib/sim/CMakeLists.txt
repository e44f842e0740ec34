# Host simulator: a scene (fruit, axis limits, cut-time source) run through
# the controller and the plant model, with fault injection and scenarios.
stemcut_add_library(NAME sim SOURCES src/scene.cc src/simulate.cc
                    PUBLIC_DEPS stemcut::plant stemcut::core stemcut::models stemcut::tune
                    PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
