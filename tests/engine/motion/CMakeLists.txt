saccade_add_test(engine_motion_test SOURCES warp_test.cpp contrast_test.cpp cmax_test.cpp normal_flow_test.cpp LIBS saccade_engine)
