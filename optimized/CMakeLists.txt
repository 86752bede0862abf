# optimized/: the reference API with batched SIMD kernels (one per instruction set, chosen at
# run time) and OpenMP over blocks of samples; bit-identical results (tests/crosscheck).
mppi_jump_add_library(optimized PEDANTIC SOURCES
  src/mpc.cpp
  src/dispatch.cpp
  src/kernel_sse2.cpp
  src/kernel_avx2.cpp
  src/kernel_avx512.cpp
)
target_link_libraries(mppi_jump_optimized PUBLIC mppi_jump::reference OpenMP::OpenMP_CXX PRIVATE mppi_jump_deps::sleef)
# Only these two files are compiled for wider vector units; they include no Eigen and no
# standard-library templates (include/mppi_jump/optimized/detail/kernel_api.hpp), so no inline code built for AVX can be
# merged into the baseline. -Wpedantic is off there: GCC vector extensions. GCC 12 warns that
# its own AVX-512 intrinsics use an uninitialised value (_mm512_undefined_*): silenced there.
set_source_files_properties(src/kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-Wno-pedantic")
set_source_files_properties(src/kernel_avx512.cpp PROPERTIES
  COMPILE_OPTIONS "-mavx512f;-mavx512dq;-Wno-pedantic;-Wno-maybe-uninitialized;-Wno-uninitialized")
set_source_files_properties(src/kernel_sse2.cpp PROPERTIES COMPILE_OPTIONS "-Wno-pedantic")

# The CMake function that compiles a user's model into batched kernels (beside the package's
# other CMake files; the kernel's headers are installed with include/mppi_jump/optimized/).
if(MPPI_JUMP_INSTALL_CMAKEDIR)
  set(batched_cmake_dir ${MPPI_JUMP_INSTALL_CMAKEDIR})
else()
  set(batched_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/mppi_jump)  # the top level's default
endif()
install(FILES ${PROJECT_SOURCE_DIR}/cmake/mppi_jump-batched.cmake DESTINATION ${batched_cmake_dir})
