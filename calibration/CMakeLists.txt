saccade_add_library(saccade_calibration
  SOURCES
    blink.cpp
    event_only.cpp
    board.cpp
    calibrate.cpp
    corner_truth.cpp
    corners.cpp
    diagnostics.cpp
    event_rgb.cpp
    joint_refine.cpp
    matlab_rig.cpp
    rig_files.cpp
  PUBLIC_LIBS
    saccade_engine Ceres::ceres
  PRIVATE_LIBS
    yaml-cpp
)
