saccade_add_test(engine_annot_test SOURCES annotation_test.cpp formats_test.cpp store_test.cpp LIBS saccade_engine)
