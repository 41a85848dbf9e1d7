find_package(benchmark REQUIRED)

# Side-by-side DRR timings: ours (parallel and serial) and ITK's RayCastInterpolateImageFunction through
# ResampleImageFilter, on the real CT volumes (LFDRR_DATA_DIR). plastimatch runs from run_benchmarks.sh.
add_executable(lfdrrBenchmark lfdrrBenchmark.cxx)
target_link_libraries(lfdrrBenchmark PRIVATE LightFieldDRR benchmark::benchmark)
target_compile_definitions(lfdrrBenchmark PRIVATE LFDRR_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")

# Registration of simulated detector images (plastimatch's exact DRR + test/lfdrrDetectorSimulator.h): two views
# and each alone, MI/CC/GC, light field and ray cast; run_detector_benchmarks.sh runs it.
find_package(CLI11 REQUIRED)
add_executable(lfdrrDetectorBenchmark lfdrrDetectorBenchmark.cxx lfdrrDetectorBenchmarkRuns.cxx)
target_link_libraries(lfdrrDetectorBenchmark PRIVATE LightFieldDRR CLI11::CLI11)
target_compile_definitions(lfdrrDetectorBenchmark PRIVATE LFDRR_DEFAULT_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data")

# The tracking benchmark's cines (plastimatch's exact DRR + test/lfdrrDetectorSimulator.h at a CSV's poses);
# run_tracking_benchmark.sh runs it.
add_executable(lfdrrTrackingCine lfdrrTrackingCine.cxx)
target_link_libraries(lfdrrTrackingCine PRIVATE LightFieldDRR CLI11::CLI11)
