# The PIL kernel interface and file format, shared by the target runner (this tree)
# and the host runner (tools/pil, host tree).
add_library(fuelpump_pil_interface INTERFACE)
target_include_directories(fuelpump_pil_interface INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
