# libFuzzer targets (clang only): configure a separate build with
#   CXX=clang++-14 cmake -S . -B build-fuzz -G Ninja -DMESHZIPPER_BUILD_FUZZ=ON \
#     -DMESHZIPPER_BUILD_TESTS=OFF -DMESHZIPPER_BUILD_BENCH=OFF
# and run build-fuzz/fuzz/ply_fuzz <corpus dir> fuzz/corpus.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "MESHZIPPER_BUILD_FUZZ needs clang (libFuzzer), e.g. CXX=clang++-14")
endif()

set(MESHZIPPER_FUZZ_SANITIZERS address,undefined)

# The code under test needs coverage instrumentation and the sanitizers too, not only the fuzz
# target; this build directory exists only for fuzzing, so the libraries are instrumented here.
foreach(lib meshzipper_core meshzipper_io)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link,${MESHZIPPER_FUZZ_SANITIZERS}
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
endforeach()

add_executable(ply_fuzz ply_fuzz.cpp)
target_link_libraries(ply_fuzz PRIVATE meshzipper_io meshzipper_core)
target_compile_options(ply_fuzz PRIVATE -fsanitize=fuzzer,${MESHZIPPER_FUZZ_SANITIZERS}
  -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
target_link_options(ply_fuzz PRIVATE -fsanitize=fuzzer,${MESHZIPPER_FUZZ_SANITIZERS})
meshzipper_warnings(ply_fuzz)
