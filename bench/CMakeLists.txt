# Benchmarks print their figures beside a baseline in one run; see bench/README.md.

# PLY read speed: binary, ASCII with fast_float, and an iostream baseline (bench/ply_bench.cpp).
add_executable(meshzipper_bench_ply ply_bench.cpp)
target_link_libraries(meshzipper_bench_ply PRIVATE meshzipper::meshzipper benchmark::benchmark)
meshzipper_warnings(meshzipper_bench_ply)

# Closest-point queries: FaceIndex (Embree 3) against CGAL's AABB tree (bench/face_index_bench.cpp).
add_executable(meshzipper_bench_face_index face_index_bench.cpp)
target_link_libraries(meshzipper_bench_face_index PRIVATE meshzipper::meshzipper benchmark::benchmark CGAL::CGAL embree)
target_include_directories(meshzipper_bench_face_index PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(meshzipper_bench_face_index PRIVATE MESHZIPPER_BENCH_DATA="${PROJECT_SOURCE_DIR}/../shared/data")
meshzipper_warnings(meshzipper_bench_face_index)

# The whole pipeline on the bunny pair and all ten scans, per-stage counters (bench/pipeline_bench.cpp);
# bench/run_pipeline_bench.sh compares the CLI with Open3D's Poisson reconstruction.
add_executable(meshzipper_bench_pipeline pipeline_bench.cpp)
target_link_libraries(meshzipper_bench_pipeline PRIVATE meshzipper::meshzipper benchmark::benchmark)
target_compile_definitions(meshzipper_bench_pipeline PRIVATE MESHZIPPER_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
meshzipper_warnings(meshzipper_bench_pipeline)

# The crossing search of the seam stages: crossings_of's hash grid against CGAL's box_intersection_d,
# with and without the exact tests (bench/crossing_search_bench.cpp).
add_executable(meshzipper_bench_crossing_search crossing_search_bench.cpp)
target_link_libraries(meshzipper_bench_crossing_search PRIVATE meshzipper::meshzipper benchmark::benchmark CGAL::CGAL)
target_include_directories(meshzipper_bench_crossing_search PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(meshzipper_bench_crossing_search PRIVATE MESHZIPPER_DATA_DIR="${PROJECT_SOURCE_DIR}/../shared/data")
meshzipper_warnings(meshzipper_bench_crossing_search)
