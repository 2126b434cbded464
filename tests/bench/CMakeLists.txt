saccade_add_bench(SOURCES core_bench.cpp detect_bench.cpp image_detect_bench.cpp io_bench.cpp bench_files.cpp sim_bench.cpp ttc_bench.cpp calib_bench.cpp LIBS saccade_test_support saccade_calibration)
if(SACCADE_GUI)
  saccade_add_bench(SOURCES gui_bench.cpp gui_open_bench.cpp live_bench.cpp LIBS saccade_app)
endif()
