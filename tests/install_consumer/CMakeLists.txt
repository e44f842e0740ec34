# A project outside stemcut that uses an installed stemcut.
cmake_minimum_required(VERSION 3.25)
project(stemcut_consumer LANGUAGES CXX)
find_package(stemcut 0.1 REQUIRED)
add_executable(consumer main.cc)
# No C++ standard set here: stemcut's targets carry cxx_std_20.
target_link_libraries(consumer PRIVATE stemcut::analysis stemcut::models)
