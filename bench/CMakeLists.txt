# Benchmarks: built with the rest of the tree, never run by the tests (see each folder's script).
add_subdirectory(continuum)
add_subdirectory(dem)
