saccade_add_test(engine_sim_test
  SOURCES
    event_simulator_test.cpp
    scenario_test.cpp
    ray_cast_test.cpp
    render_memo_test.cpp
    scene_test.cpp
    tiled_steps_test.cpp
    sensor_noise_test.cpp
    ranked_floats_test.cpp
  LIBS saccade_engine
)
