// Thread setup: the no-privilege path, forced and (as root) real, and pinning.
#include <gtest/gtest.h>

#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <string>

#include "fuelpump/rt/rt_thread.hpp"

namespace rt = fuelpump::rt;

namespace {
constexpr uid_t kNobody = 65534;

std::string read_all(std::FILE* f) {
  std::rewind(f);
  std::string s;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), f) != nullptr) s += buf;
  return s;
}

int count_lines(const std::string& s) {
  int n = 0;
  for (const char c : s) n += c == '\n' ? 1 : 0;
  return n;
}

// Run fn in a child process; its exit status is the verdict.
template <typename Fn>
int in_child(Fn fn) {
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) _exit(fn());
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100;
}
}  // namespace

TEST(RtThread, ForcedNoPrivilegeRunsAnywaySaysSoOnceAndMarksIt) {
  std::FILE* notice = std::tmpfile();
  ASSERT_NE(notice, nullptr);
  rt::RtThreadConfig cfg;
  cfg.priority = 80;
  cfg.lock_memory = true;
  cfg.cpu_dma_latency_zero = true;
  cfg.prefault_stack_bytes = 64 * 1024;
  cfg.force_unprivileged = true;
  cfg.notice = notice;
  const rt::RtSetupResult r = rt::setup_realtime_thread(cfg);
  EXPECT_FALSE(r.privileged);
  EXPECT_TRUE(r.forced_unprivileged);
  EXPECT_FALSE(r.fifo);
  EXPECT_FALSE(r.memory_locked);
  EXPECT_FALSE(r.dma_latency_zero);
  EXPECT_EQ(r.fifo_errno, EPERM);
  EXPECT_STREQ(r.policy(), "SCHED_OTHER");
  EXPECT_EQ(r.prefaulted_stack_bytes, 64U * 1024U);
  EXPECT_EQ(sched_getscheduler(0), SCHED_OTHER);
  const std::string text = read_all(notice);
  EXPECT_EQ(count_lines(text), 1) << text;
  EXPECT_NE(text.find("privileged=false"), std::string::npos) << text;
  std::fclose(notice);
}

TEST(RtThread, NothingAskedIsPrivilegedAndSilent) {
  std::FILE* notice = std::tmpfile();
  ASSERT_NE(notice, nullptr);
  rt::RtThreadConfig cfg;
  cfg.notice = notice;
  const rt::RtSetupResult r = rt::setup_realtime_thread(cfg);
  EXPECT_TRUE(r.privileged);
  EXPECT_TRUE(read_all(notice).empty());
  std::fclose(notice);
}

TEST(RtThread, RealEpermAsAnUnprivilegedUser) {
  if (geteuid() != 0) {
    // already unprivileged: SCHED_FIFO is refused unless RLIMIT_RTPRIO allows it
    rt::RtThreadConfig cfg;
    cfg.priority = 80;
    cfg.notice = nullptr;
    const rt::RtSetupResult r = rt::setup_realtime_thread(cfg);
    if (r.fifo) GTEST_SKIP() << "RLIMIT_RTPRIO grants SCHED_FIFO to this user";
    EXPECT_FALSE(r.privileged);
    EXPECT_EQ(r.fifo_errno, EPERM);
    return;
  }
  const int verdict = in_child([] {
    if (setgid(kNobody) != 0 || setuid(kNobody) != 0) return 10;
    rt::RtThreadConfig cfg;
    cfg.priority = 80;
    cfg.lock_memory = true;
    cfg.cpu_dma_latency_zero = true;
    cfg.notice = nullptr;
    const rt::RtSetupResult r = rt::setup_realtime_thread(cfg);
    if (r.privileged || r.fifo || r.memory_locked || r.dma_latency_zero) return 11;
    if (r.fifo_errno != EPERM) return 12;
    if (sched_getscheduler(0) != SCHED_OTHER) return 13;
    return 0;
  });
  EXPECT_EQ(verdict, 0);
}

TEST(RtThread, FifoAndMlockallWhenPrivileged) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root";
  const int verdict = in_child([] {
    rt::RtThreadConfig cfg;
    cfg.priority = 10;
    cfg.lock_memory = true;
    cfg.notice = nullptr;
    const rt::RtSetupResult r = rt::setup_realtime_thread(cfg);
    if (!r.privileged || !r.fifo || !r.memory_locked) return 20;
    if (sched_getscheduler(0) != SCHED_FIFO) return 21;
    return 0;
  });
  EXPECT_EQ(verdict, 0);
}

TEST(RtThread, PinsToACpu) {
  const int verdict = in_child([] {
    rt::RtThreadConfig cfg;
    cfg.cpu = 0;
    cfg.notice = nullptr;
    const rt::RtSetupResult r = rt::setup_realtime_thread(cfg);
    if (!r.pinned || r.cpu != 0) return 30;
    sched_yield();
    return sched_getcpu() == 0 ? 0 : 31;
  });
  EXPECT_EQ(verdict, 0);
}

TEST(RtThread, ABadCpuIsReportedNotFatal) {
  std::FILE* notice = std::tmpfile();
  ASSERT_NE(notice, nullptr);
  rt::RtThreadConfig cfg;
  cfg.cpu = 4000;
  cfg.notice = notice;
  const rt::RtSetupResult r = rt::setup_realtime_thread(cfg);
  EXPECT_FALSE(r.pinned);
  EXPECT_NE(r.affinity_errno, 0);
  EXPECT_TRUE(r.privileged);  // not a privilege
  EXPECT_EQ(count_lines(read_all(notice)), 1);
  std::fclose(notice);
}
