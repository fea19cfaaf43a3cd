# fuelpump-fil-bridge: the Cortex-M4F image under qemu-system-arm as the rig's
# firmware node (README.md here). The image itself is built by the cross build
# (firmware/targets/qemu_mps2, fuelpump-fil-m4f.elf in <host build>/pil-target/fil/).
add_executable(fuelpump-fil-bridge bridge_main.cpp)
target_include_directories(fuelpump-fil-bridge PRIVATE
  ${PROJECT_SOURCE_DIR}/firmware/targets/qemu_mps2   # fil_records.hpp (portable)
  ${PROJECT_SOURCE_DIR}/firmware/linux)              # firmware_step_log.hpp (the CSV writer)
find_package(Threads REQUIRED)
target_link_libraries(fuelpump-fil-bridge PRIVATE fuelpump_app fuelpump_hal_linux fuelpump_cli Threads::Threads
  fuelpump_warnings)
