saccade_add_test(engine_live_test SOURCES live_test.cpp LIBS saccade_engine)
