configure_file(core/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/engine/core/version.h @ONLY)

saccade_add_library(saccade_engine
  SOURCES
    core/camera_model.cpp
    core/event_buffer.cpp
    core/event_span.cpp
    core/log.cpp
    core/mapped_file.cpp
    core/status.cpp
  PUBLIC_LIBS
    Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt saccade_opencv Threads::Threads
  PRIVATE_LIBS
    spdlog::spdlog
)
target_include_directories(saccade_engine PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
