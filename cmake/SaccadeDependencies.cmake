# Every third-party package the build uses, found once here. scripts/setup-deps installs them.

find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d videoio objdetect dnn ml)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
# Only the C library: the serial HDF5 (VTK pulls in the MPI variant, which we do not want).
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LZ4 REQUIRED IMPORTED_TARGET liblz4)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# ISA-L's deflate for the PNG frames the simulator writes (engine/io/png_writer.h).
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
find_package(FlatBuffers REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(liblzf REQUIRED)

if(NOT TARGET saccade_opencv)
  add_library(saccade_opencv INTERFACE)
  target_include_directories(saccade_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
  # imgcodecs and videoio only in the media module (engine/core/media.h) and in
  # what uses them directly (tests, the GUI): they cost every process that links
  # them about 0.17 s at start.
  target_link_libraries(saccade_opencv INTERFACE opencv_core opencv_imgproc opencv_calib3d opencv_features2d
    opencv_objdetect opencv_dnn opencv_ml)
  add_library(saccade_opencv_media INTERFACE)
  target_link_libraries(saccade_opencv_media INTERFACE saccade_opencv opencv_imgcodecs opencv_videoio)
  add_library(saccade_hdf5 INTERFACE)
  target_include_directories(saccade_hdf5 SYSTEM INTERFACE ${HDF5_C_INCLUDE_DIRS} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(saccade_hdf5 INTERFACE ${HDF5_C_LIBRARIES} ${HDF5_LIBRARIES})
  target_compile_definitions(saccade_hdf5 INTERFACE ${HDF5_DEFINITIONS})
endif()

if(SACCADE_GUI)
  find_package(Qt5 5.15 REQUIRED COMPONENTS Core Gui Widgets Charts Svg OpenGL Test)
  find_package(VTK 9 REQUIRED COMPONENTS
    GUISupportQt RenderingOpenGL2 RenderingCore RenderingAnnotation RenderingFreeType
    RenderingContextOpenGL2 InteractionStyle InteractionWidgets FiltersSources CommonCore
    CommonDataModel)
endif()

if(SACCADE_TESTS OR SACCADE_BENCH)
  find_package(GTest REQUIRED)  # the test support library, which the benchmarks use too
  find_package(ZLIB REQUIRED)  # the PNG writer's tests check its CRCs and stream with zlib
endif()
if(SACCADE_BENCH)
  find_package(benchmark REQUIRED)
endif()

# The real recordings shared between checkouts live next to the checkout.
set(SACCADE_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding data/real and the notes")

if(SACCADE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SACCADE_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  # Every library is instrumented for coverage and checked by ASan + UBSan; the
  # fuzz targets add libFuzzer's main, and the tests, linked without it, run
  # under the same sanitizers (the ASan runtime has the coverage hooks).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SACCADE_TSAN)
  if(SACCADE_SANITIZE)
    message(FATAL_ERROR "SACCADE_TSAN and SACCADE_SANITIZE cannot be combined (ThreadSanitizer excludes ASan)")
  endif()
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(SACCADE_SANITIZE AND NOT SACCADE_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
