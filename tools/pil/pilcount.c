/* pilcount: a QEMU TCG plugin that counts the guest instructions executed between two
 * marker functions, window by window.
 *
 *   qemu-system-arm ... -plugin libpilcount.so,start=0x<addr>,stop=0x<addr>[,out=<file>]
 *                   -d plugin [-D <log>]
 *
 * start/stop are the addresses of pil_marker_start and pil_marker_stop (nm; the Thumb
 * bit is ignored). A window opens when the first instruction of `start` executes and
 * closes when the first instruction of `stop` executes; its count is the number of
 * instructions executed in between, the start marker's first instruction included and
 * the stop marker's excluded. Every executed instruction adds 1 to a counter (an inline
 * add, no callback); the two marker instructions carry a callback that reads it.
 * `out` receives one count per line, in window order; the summary goes to the QEMU log. */
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "qemu_plugin_api.h"

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

static uint64_t g_executed;      /* instructions executed so far (one vCPU on mps2) */
static uint64_t g_window_start;  /* g_executed when the open window opened */
static int g_window_open;
static uint64_t g_start_address;
static uint64_t g_stop_address;
static FILE* g_out;

static uint64_t g_windows;
static uint64_t g_sum;
static uint64_t g_min = UINT64_MAX;
static uint64_t g_max;
static uint64_t g_unmatched; /* stop without start, or start inside an open window */

static void on_start(unsigned int vcpu_index, void* userdata) {
  (void)vcpu_index;
  (void)userdata;
  if (g_window_open) {
    ++g_unmatched;
  }
  g_window_open = 1;
  g_window_start = g_executed;
}

static void on_stop(unsigned int vcpu_index, void* userdata) {
  (void)vcpu_index;
  (void)userdata;
  if (!g_window_open) {
    ++g_unmatched;
    return;
  }
  g_window_open = 0;
  const uint64_t count = g_executed - g_window_start;
  ++g_windows;
  g_sum += count;
  g_min = count < g_min ? count : g_min;
  g_max = count > g_max ? count : g_max;
  if (g_out != NULL) {
    fprintf(g_out, "%" PRIu64 "\n", count);
  }
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb* tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn* insn = qemu_plugin_tb_get_insn(tb, i);
    const uint64_t address = qemu_plugin_insn_vaddr(insn);
    /* The marker callbacks are registered before the inline add of the same
     * instruction; either order gives the same differences. */
    if (address == g_start_address) {
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_start, QEMU_PLUGIN_CB_NO_REGS, NULL);
    } else if (address == g_stop_address) {
      qemu_plugin_register_vcpu_insn_exec_cb(insn, on_stop, QEMU_PLUGIN_CB_NO_REGS, NULL);
    }
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &g_executed, 1);
  }
}

static void on_qemu_exit(qemu_plugin_id_t id, void* userdata) {
  (void)id;
  (void)userdata;
  char line[256];
  if (g_windows == 0) {
    snprintf(line, sizeof line, "pilcount: no window (start=0x%" PRIx64 " stop=0x%" PRIx64 ")\n",
             g_start_address, g_stop_address);
  } else {
    snprintf(line, sizeof line,
             "pilcount: windows %" PRIu64 " instructions min %" PRIu64 " mean %.3f max %" PRIu64
             " unmatched %" PRIu64 "\n",
             g_windows, g_min, (double)g_sum / (double)g_windows, g_max, g_unmatched);
  }
  qemu_plugin_outs(line);
  if (g_out != NULL) {
    fclose(g_out);
    g_out = NULL;
  }
}

static int parse_address(const char* text, uint64_t* address) {
  char* end = NULL;
  const unsigned long long value = strtoull(text, &end, 0);
  if (end == text || *end != '\0') {
    return 0;
  }
  *address = (uint64_t)value & ~(uint64_t)1; /* drop the Thumb bit */
  return 1;
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t* info, int argc,
                                           char** argv) {
  (void)info;
  int have_start = 0;
  int have_stop = 0;
  for (int i = 0; i < argc; ++i) {
    if (strncmp(argv[i], "start=", 6) == 0) {
      have_start = parse_address(argv[i] + 6, &g_start_address);
    } else if (strncmp(argv[i], "stop=", 5) == 0) {
      have_stop = parse_address(argv[i] + 5, &g_stop_address);
    } else if (strncmp(argv[i], "out=", 4) == 0) {
      g_out = fopen(argv[i] + 4, "w");
      if (g_out == NULL) {
        fprintf(stderr, "pilcount: cannot write %s\n", argv[i] + 4);
        return -1;
      }
    } else {
      fprintf(stderr, "pilcount: unknown argument '%s' (start=, stop=, out=)\n", argv[i]);
      return -1;
    }
  }
  if (!have_start || !have_stop || g_start_address == g_stop_address) {
    fprintf(stderr, "pilcount: needs start=<address> and stop=<address>, different\n");
    return -1;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
  qemu_plugin_register_atexit_cb(id, on_qemu_exit, NULL);
  return 0;
}
