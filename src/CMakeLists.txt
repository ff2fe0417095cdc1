# The library is three static parts, so that each can be built and tested on its own; the public
# target meshzipper::meshzipper links all of them. Explicit source lists, no GLOB.

# Mesh model, transforms, range-grid triangulation, validation, the virtual scanner.
add_library(meshzipper_core STATIC
  core/errors.cpp
  core/types.cpp
  core/mesh.cpp
  core/range_grid.cpp
  core/validation.cpp
  core/virtual_scanner.cpp
)
target_include_directories(meshzipper_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
meshzipper_warnings(meshzipper_core)

# Readers and writers of meshes and alignment files.
add_library(meshzipper_io STATIC
  io/file_util.cpp
  io/ply_read.cpp
  io/ply_write.cpp
  io/obj.cpp
  io/off.cpp
  io/stl.cpp
  io/mesh_io.cpp
  io/alignment.cpp
  io/project.cpp
)
target_include_directories(meshzipper_io PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshzipper_io PUBLIC meshzipper_core PRIVATE FastFloat::fast_float)
meshzipper_warnings(meshzipper_io)

# The zipperer: Marras et al. 2010, stage by stage, in pipeline order.
add_library(meshzipper_zipper STATIC
  core/zip_mesh.cpp
  spatial/face_index.cpp
  pipeline/preprocess.cpp
  erosion/quality.cpp
  erosion/redundancy.cpp
  erosion/border_faces.cpp
  erosion/erode.cpp
  erosion/islands.cpp
  erosion/seed_holes.cpp
  clipping/refine.cpp
  clipping/retriangulate.cpp
  clipping/clip.cpp
  cleaning/clean_seam.cpp
  cleaning/crossing_search.cpp
  cleaning/relax_seam.cpp
  cleaning/patches.cpp
  cleaning/repair.cpp
  cleaning/untangle.cpp
  pipeline/report.cpp
  pipeline/zipper.cpp
)
target_include_directories(meshzipper_zipper PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(meshzipper_zipper PUBLIC meshzipper_core
  PRIVATE CGAL::CGAL embree TBB::tbb nlohmann_json::nlohmann_json Threads::Threads)
meshzipper_warnings(meshzipper_zipper)

add_library(meshzipper INTERFACE)
target_link_libraries(meshzipper INTERFACE meshzipper_core meshzipper_io meshzipper_zipper)
add_library(meshzipper::meshzipper ALIAS meshzipper)
