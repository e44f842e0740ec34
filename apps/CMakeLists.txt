add_subdirectory(stemcut)
