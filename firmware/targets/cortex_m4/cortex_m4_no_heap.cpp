// No heap on the target. Allocation is a link error (see CMakeLists.txt: --wrap of
// malloc and friends); delete stays linkable because a class with a virtual destructor
// references it from its deleting destructor, which is never called without new.
#include <cstddef>

#include "fuelpump/targets/cortex_m4_runtime.h"
#include "fuelpump/targets/exit_status.h"

void operator delete(void*) noexcept { fuelpump_board_exit(FUELPUMP_EXIT_DELETE); }
void operator delete(void*, std::size_t) noexcept { fuelpump_board_exit(FUELPUMP_EXIT_DELETE); }
