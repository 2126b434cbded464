saccade_add_test(engine_io_test
  SOURCES
    aedat_legacy_test.cpp
    cache_test.cpp
    faults_test.cpp
    hdf5_test.cpp
    isolated_reader_test.cpp
    frames_test.cpp
    npy_test.cpp
    sensors_test.cpp
    raw_test.cpp
    real_samples_test.cpp
    registry_test.cpp
    session_file_test.cpp
    text_test.cpp
    writers_test.cpp
  LIBS saccade_engine saccade_calibration saccade_hdf5
)
