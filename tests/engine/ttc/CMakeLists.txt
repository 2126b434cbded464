saccade_add_test(engine_ttc_test SOURCES ablation_test.cpp ettc_test.cpp rgb_runner_test.cpp scale_search_test.cpp LIBS saccade_engine)
