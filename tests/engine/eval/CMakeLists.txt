saccade_add_test(engine_eval_test SOURCES coco_test.cpp LIBS saccade_engine)
