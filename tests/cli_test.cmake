message(STATUS "cli tests being written")
