# HAL: the interface the application loop uses, and its backends (see the HIL issue).
add_library(fuelpump_hal INTERFACE)
target_include_directories(fuelpump_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
