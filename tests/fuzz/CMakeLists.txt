# libFuzzer targets (SACCADE_FUZZ=ON, clang): one per event reader and one per
# other kind of user file. scripts/fuzz builds them, seeds them and runs each for
# a bounded time.
function(saccade_fuzz_target name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE ${ARGN})
  target_link_libraries(${name} PRIVATE saccade_engine saccade_calibration)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

saccade_fuzz_target(fuzz-raw reader_fuzz.cpp SACCADE_FUZZ_FORMAT="raw" SACCADE_FUZZ_EXT=".raw")
saccade_fuzz_target(fuzz-dat reader_fuzz.cpp SACCADE_FUZZ_FORMAT="dat" SACCADE_FUZZ_EXT=".dat")
saccade_fuzz_target(fuzz-aedat4 reader_fuzz.cpp SACCADE_FUZZ_FORMAT="aedat4" SACCADE_FUZZ_EXT=".aedat4")
saccade_fuzz_target(fuzz-hdf5 reader_fuzz.cpp SACCADE_FUZZ_FORMAT="hdf5" SACCADE_FUZZ_EXT=".h5")
saccade_fuzz_target(fuzz-csv reader_fuzz.cpp SACCADE_FUZZ_FORMAT="csv" SACCADE_FUZZ_EXT=".csv")
saccade_fuzz_target(fuzz-npy reader_fuzz.cpp SACCADE_FUZZ_FORMAT="npy" SACCADE_FUZZ_EXT=".npy")
saccade_fuzz_target(fuzz-sxc reader_fuzz.cpp SACCADE_FUZZ_FORMAT="sxc" SACCADE_FUZZ_EXT=".sxc")
saccade_fuzz_target(fuzz-session files_fuzz.cpp SACCADE_FUZZ_KIND="session")
saccade_fuzz_target(fuzz-rig files_fuzz.cpp SACCADE_FUZZ_KIND="rig")
saccade_fuzz_target(fuzz-boxes files_fuzz.cpp SACCADE_FUZZ_KIND="boxes")
saccade_fuzz_target(fuzz-series files_fuzz.cpp SACCADE_FUZZ_KIND="series")
saccade_fuzz_target(fuzz-coco files_fuzz.cpp SACCADE_FUZZ_KIND="coco")
saccade_fuzz_target(fuzz-annot files_fuzz.cpp SACCADE_FUZZ_KIND="annot")
