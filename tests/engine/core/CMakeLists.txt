saccade_add_test(engine_core_test
  SOURCES
    camera_model_test.cpp
    event_buffer_test.cpp
    event_span_test.cpp
    log_test.cpp
    options_test.cpp
    parallel_test.cpp
    progress_test.cpp
    status_test.cpp
    storage_test.cpp
  LIBS saccade_engine
)
