configure_file(core/version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/engine/core/version.h @ONLY)

# AEDAT4 flatbuffer schemas -> C++ headers (generated/engine/io/aedat4/*_generated.h).
find_program(SACCADE_FLATC flatc REQUIRED)
set(aedat4_schemas events frame file_data_table imus ioheader triggers)
set(aedat4_headers "")
set(aedat4_out ${CMAKE_CURRENT_BINARY_DIR}/generated/engine/io/aedat4)
foreach(s IN LISTS aedat4_schemas)
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/io/aedat4/${s}.fbs)
  set(out ${aedat4_out}/${s}_generated.h)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -E make_directory ${aedat4_out}
    COMMAND ${SACCADE_FLATC} --cpp -o ${aedat4_out} ${src}
    DEPENDS ${src} COMMENT "flatc ${s}.fbs" VERBATIM)
  list(APPEND aedat4_headers ${out})
endforeach()
add_custom_target(saccade_aedat4_schemas DEPENDS ${aedat4_headers})

saccade_add_library(saccade_engine
  SOURCES
    annot/annotation.cpp
    annot/annotation_store.cpp
    annot/coco_format.cpp
    annot/cross_camera.cpp
    annot/cvat_format.cpp
    annot/document.cpp
    annot/event_boxes_format.cpp
    annot/formats.cpp
    annot/frame_sampling.cpp
    annot/saccade_json.cpp
    annot/yolo_mot_format.cpp
    core/atomic_file.cpp
    core/camera_model.cpp
    core/event_buffer.cpp
    core/event_span.cpp
    core/event_store.cpp
    core/live_event_store.cpp
    core/json_file.cpp
    core/opencv_text.cpp
    core/log.cpp
    core/media.cpp
    core/mapped_file.cpp
    core/ms_index.cpp
    core/parallel.cpp
    core/process.cpp
    core/status.cpp
    io/aedat2_reader.cpp
    io/aedat3_reader.cpp
    io/aedat4_format.cpp
    io/aedat4_packets.cpp
    io/aedat_legacy.cpp
    io/aedat4_reader.cpp
    io/boxes.cpp
    io/csv_table.cpp
    io/csv_writer.cpp
    io/cache_dir.cpp
    io/cache_reader.cpp
    io/dat_reader.cpp
    io/frames.cpp
    io/hdf5_reader.cpp
    io/hdf5_util.cpp
    io/hdf5_writer.cpp
    io/hdf5_event_writer.cpp
    io/isolated_reader.cpp
    io/native_cache.cpp
    io/npy.cpp
    io/npy_reader.cpp
    io/open.cpp
    io/deflate_literals.cpp
    io/png_writer.cpp
    io/raw_decoders.cpp
    io/raw_writers.cpp
    io/raw_stream_writer.cpp
    io/raw_header.cpp
    io/raw_reader.cpp
    io/read_options.cpp
    io/reader.cpp
    io/reader_util.cpp
    io/sensors.cpp
    io/recording.cpp
    io/text_reader.cpp
    io/ttc_series.cpp
    io/writers.cpp
    live/live_source.cpp
    live/net.cpp
    live/replay_server.cpp
    live/stream_encoder.cpp
    live/stream_decoder.cpp
    motion/cmax.cpp
    motion/contrast.cpp
    motion/normal_flow.cpp
    motion/pixel_event_index.cpp
    motion/warp.cpp
    motion/window_events.cpp
    repr/bilateral.cpp
    repr/event_frame.cpp
    repr/linear_time_surface.cpp
    repr/noise_filter.cpp
    core/rig.cpp
    session/open_input.cpp
    session/sequence.cpp
    session/session_file.cpp
    sim/event_simulator.cpp
    sim/event_simulator_tiles.cpp
    sim/ranked_floats.cpp
    sim/generate.cpp
    sim/motion.cpp
    sim/scenario.cpp
    sim/scenario_calibration_rig.cpp
    sim/scenario_car_park.cpp
    sim/scenario_drone.cpp
    sim/scenario_forward_collision.cpp
    sim/scenario_helpers.cpp
    sim/scenario_slider.cpp
    sim/scenario_ventral_landing.cpp
    sim/sensor_noise.cpp
    sim/ray_cast.cpp
    sim/scene.cpp
    sim/texture.cpp
    ttc/ablation.cpp
    ttc/box_track.cpp
    ttc/ttc_batches.cpp
    ttc/ttc_inputs.cpp
    ttc/ettc.cpp
    ttc/scale_search.cpp
    ttc/rgb_ttc.cpp
    ttc/ttc_runner.cpp
    detect/box_transfer.cpp
    detect/dbscan.cpp
    detect/epcnet.cpp
    detect/hog_svm.cpp
    detect/image_detector.cpp
    detect/proposals.cpp
    detect/ego_motion.cpp
    detect/obstacle.cpp
    detect/obstacle_track.cpp
    detect/obstacle_sensors.cpp
    eval/coco.cpp
    eval/coco_boxes.cpp
    eval/coco_json.cpp
    eval/detection_metrics.cpp
    eval/ttc_metrics.cpp
    ${aedat4_headers}
  PUBLIC_LIBS
    Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt saccade_opencv Threads::Threads
  PRIVATE_LIBS
    spdlog::spdlog saccade_hdf5 PkgConfig::LZ4 PkgConfig::ZSTD PkgConfig::ISAL flatbuffers::flatbuffers tinyxml2::tinyxml2 liblzf::liblzf Ceres::ceres
)
add_dependencies(saccade_engine saccade_aedat4_schemas saccade_media)
target_link_libraries(saccade_engine PRIVATE ${CMAKE_DL_LIBS})

# OpenCV's image and video codecs, opened by engine/core/media.cpp on first use.
add_library(saccade_media MODULE media/media_module.cpp)
set_target_properties(saccade_media PROPERTIES PREFIX "lib" OUTPUT_NAME saccade_media
  CXX_VISIBILITY_PRESET hidden)
target_include_directories(saccade_media PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_options(saccade_media PRIVATE ${SACCADE_WARNINGS})
target_link_libraries(saccade_media PRIVATE saccade_opencv_media)
set_source_files_properties(core/media.cpp PROPERTIES COMPILE_DEFINITIONS
  "SACCADE_MEDIA_BUILD_MODULE=\"$<TARGET_FILE:saccade_media>\"")
# `#pragma omp simd` reductions in the hot per-window loops (no OpenMP runtime).
set_source_files_properties(motion/normal_flow.cpp PROPERTIES COMPILE_OPTIONS -fopenmp-simd)
# The per-pixel selects of the obstacle images vectorise only without trapping
# math (nothing here reads floating-point exception flags; results are unchanged).
set_source_files_properties(detect/obstacle.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
# The RGB noise rounds as the standard library's generators do, one operation at a
# time (no contraction); its loops vectorise only without errno and trapping math,
# which change no value.
set_source_files_properties(sim/sensor_noise.cpp PROPERTIES COMPILE_OPTIONS
  "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
# The ray caster's and the textures' AVX-512 builds have fused multiply-adds, which C++
# mode would contract a * b + c into: each build must round as the scalar code does.
set_source_files_properties(sim/ray_cast.cpp sim/texture.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
target_include_directories(saccade_engine PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
