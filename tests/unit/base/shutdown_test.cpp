#include "svr/base/shutdown.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace svr {
namespace {

using namespace std::chrono_literals;

// Generous bound for a signal to travel to the watcher on a loaded 2-core machine.
constexpr auto kDeliveryTimeout = 5000ms;

bool IsBlockedInThisThread(int signal_number) {
  sigset_t mask;
  pthread_sigmask(SIG_BLOCK, nullptr, &mask);
  return sigismember(&mask, signal_number) == 1;
}

// Sends `signal_number` to the whole process from another thread, as kill(1) would.
void KillProcessFromAnotherThread(int signal_number) {
  std::thread([signal_number] { ::kill(::getpid(), signal_number); }).join();
}

TEST(ShutdownSignal, SigtermFromAnotherThreadEndsWait) {
  ShutdownSignal shutdown;
  EXPECT_FALSE(shutdown.Requested());
  KillProcessFromAnotherThread(SIGTERM);
  ASSERT_TRUE(shutdown.WaitFor(kDeliveryTimeout));
  shutdown.Wait();  // returns at once now
  EXPECT_TRUE(shutdown.Requested());
  EXPECT_EQ(shutdown.SignalNumber(), SIGTERM);
}

TEST(ShutdownSignal, SigintIsRecordedToo) {
  ShutdownSignal shutdown;
  KillProcessFromAnotherThread(SIGINT);
  ASSERT_TRUE(shutdown.WaitFor(kDeliveryTimeout));
  EXPECT_EQ(shutdown.SignalNumber(), SIGINT);
}

TEST(ShutdownSignal, RequestEndsWaitOfAnotherThreadWithSignalNumberZero) {
  ShutdownSignal shutdown;
  std::thread waiter([&shutdown] { shutdown.Wait(); });
  shutdown.Request();
  waiter.join();
  EXPECT_TRUE(shutdown.Requested());
  EXPECT_EQ(shutdown.SignalNumber(), 0);
}

TEST(ShutdownSignal, FirstCauseWins) {
  ShutdownSignal shutdown;
  shutdown.Request();
  KillProcessFromAnotherThread(SIGTERM);
  std::this_thread::sleep_for(50ms);  // let the watcher take the signal
  EXPECT_EQ(shutdown.SignalNumber(), 0);
}

TEST(ShutdownSignal, WaitForTimesOutWithoutRequest) {
  ShutdownSignal shutdown;
  const auto start = std::chrono::steady_clock::now();
  EXPECT_FALSE(shutdown.WaitFor(30ms));
  EXPECT_GE(std::chrono::steady_clock::now() - start, 30ms);
  EXPECT_FALSE(shutdown.Requested());
}

TEST(ShutdownSignal, SecondInstanceThrowsLogicError) {
  ShutdownSignal first;
  try {
    ShutdownSignal second;
    FAIL() << "expected std::logic_error";
  } catch (const std::logic_error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("ShutdownSignal: an instance already exists"));
  }
  EXPECT_FALSE(first.Requested());
}

TEST(ShutdownSignal, NewInstanceCanFollowADestroyedOne) {
  { ShutdownSignal first; }
  ShutdownSignal second;
  second.Request();
  EXPECT_TRUE(second.Requested());
}

TEST(ShutdownSignal, BlocksSignalsForLaterThreadsAndRestoresTheMask) {
  ASSERT_FALSE(IsBlockedInThisThread(SIGTERM));
  {
    ShutdownSignal shutdown;
    EXPECT_TRUE(IsBlockedInThisThread(SIGINT));
    bool blocked_in_new_thread = false;
    std::thread([&] { blocked_in_new_thread = IsBlockedInThisThread(SIGTERM); }).join();
    EXPECT_TRUE(blocked_in_new_thread);
  }
  EXPECT_FALSE(IsBlockedInThisThread(SIGTERM));
  EXPECT_FALSE(IsBlockedInThisThread(SIGINT));
}

TEST(ShutdownSignal, SignalPendingAtDestructionDoesNotKillTheProcess) {
  {
    ShutdownSignal shutdown;
    shutdown.Request();
    ::kill(::getpid(), SIGTERM);  // may still be pending when the destructor runs
  }
  SUCCEED();  // reaching this line is the test
}

TEST(RunUntilShutdown, ASignalStopsTheRunLoop) {
  ShutdownSignal shutdown;
  std::atomic<bool> saw_stop{false};
  std::thread killer([] {
    std::this_thread::sleep_for(50ms);
    ::kill(::getpid(), SIGTERM);
  });
  RunUntilShutdown(shutdown, [&](const std::atomic<bool>& stop) {
    while (!stop) std::this_thread::sleep_for(1ms);
    saw_stop = true;
  });
  killer.join();
  EXPECT_TRUE(saw_stop);
  EXPECT_EQ(shutdown.SignalNumber(), SIGTERM);
}

TEST(RunUntilShutdown, ALoopThatEndsOrThrowsEndsTheProgramAndItsErrorIsRethrown) {
  {
    ShutdownSignal shutdown;
    RunUntilShutdown(shutdown, [](const std::atomic<bool>&) {});  // returns at once
    EXPECT_TRUE(shutdown.Requested());
  }
  ShutdownSignal shutdown;
  EXPECT_THROW(RunUntilShutdown(shutdown, [](const std::atomic<bool>&) { throw std::runtime_error("broken"); }),
               std::runtime_error);
}

}  // namespace
}  // namespace svr
