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

# The kernels' tests again on the AVX2 builds, which a machine with AVX-512 would otherwise
# never run: each build is checked to the bit against the scalar definitions.
if(TARGET engine_sim_test)
  add_test(NAME engine_sim_test_avx2
           COMMAND engine_sim_test --gtest_color=no
                   --gtest_filter=RayCast.*:TextureTest.*:SensorNoise.*:TileRenderTest.*)
  get_test_property(engine_sim_test ENVIRONMENT sim_test_environment)
  set_tests_properties(engine_sim_test_avx2 PROPERTIES
    ENVIRONMENT "${sim_test_environment};SACCADE_NO_AVX512=1"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endif()
