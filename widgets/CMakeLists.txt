set(CMAKE_AUTOMOC ON)
saccade_add_library(saccade_widgets
  SOURCES
    corner_gallery.cpp
    image_view.cpp
    log_view.cpp
    message_panel.cpp
    pattern_window.cpp
    plot_export.cpp
    plot_panel.cpp
    reprojection_chart.cpp
    rig_view.cpp
    space_time_view.cpp
    timeline_widget.cpp
  PUBLIC_LIBS
    saccade_calibration saccade_engine
    Qt5::Widgets Qt5::Charts Qt5::Svg Qt5::OpenGL
    ${VTK_LIBRARIES}
)
vtk_module_autoinit(TARGETS saccade_widgets MODULES ${VTK_LIBRARIES})
