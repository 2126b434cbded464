saccade_add_library(saccade_calibration
  SOURCES
    board.cpp
  PUBLIC_LIBS
    saccade_engine Ceres::ceres
)
