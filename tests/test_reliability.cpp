// SPDX-License-Identifier: MIT
// Long-running and failure behaviour: one compiled graph run 10,000 times (identical outputs, no
// growth in host or device memory), two threads with their own executors on one device, injected
// out-of-memory during compile and a failing submit (clear errors, everything freed, the device
// still usable after).
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <thread>

#include "engine/error.h"
#include "engine/executor.h"
#include "kernels/ops.h"
#include "tests/kernel_check.h"
#include "vmp/model/model.h"
#include "vmp/model/random_weights.h"

namespace {

// Under AddressSanitizer every malloc (lavapipe's too) keeps its stack in the sanitizer's depot and
// freed memory sits in quarantine, so the process grows for reasons that are not vmp's: the sanitizer
// build runs a shorter soak and checks only the outputs and the device memory.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

uint64_t resident_bytes() {
  std::ifstream f("/proc/self/statm");
  uint64_t size = 0, resident = 0;
  f >> size >> resident;
  return resident * uint64_t(sysconf(_SC_PAGESIZE));
}

std::vector<float> seeded(size_t n, uint32_t seed) {
  std::vector<float> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = float(((i * 2654435761u + seed * 40503u) % 2001) / 1000.0 - 1.0);
  return v;
}

class Reliability : public vmp_test::DeviceTest {
 protected:
  engine::OpRegistry ops_;
  void SetUp() override {
    DeviceTest::SetUp();
    kernels::register_ops(ops_);
  }
  engine::Graph encoder() { return vmp::stage_graph("motion_encoder", 1, 16, vmp::MotionConfig::tiny(), vmp::VideoEncoderConfig::tiny()); }
  engine::Graph generator() { return vmp::stage_graph("motion_generator", 2, 12, vmp::MotionConfig::tiny(), vmp::VideoEncoderConfig::tiny()); }
  std::vector<float> run_encoder(engine::Executor& ex) {
    ex.set_input("x", seeded(16 * 157, 1));
    ex.set_input("key_padding", std::vector<float>(18, 0.f));
    ex.run();
    return ex.output("mu");
  }
  std::vector<float> run_generator(engine::Executor& ex) {
    ex.set_input("z", seeded(2 * 32, 2));
    ex.set_input("key_padding", std::vector<float>(24, 0.f));
    ex.run();
    return ex.output("raw_motion");
  }
};

TEST_F(Reliability, TenThousandRunsGiveIdenticalOutputsAndNoMemoryGrowth) {
  const engine::Graph g = encoder();
  engine::Executor ex(dev(), g, ops_, vmp::random_model_weight);
  const std::vector<float> first = run_encoder(ex);
  for (int i = 0; i < 100; ++i) run_encoder(ex);  // warm: allocator pools, validation-layer state
  const uint64_t host0 = resident_bytes(), device0 = dev().allocated_bytes();
  const auto start = std::chrono::steady_clock::now();
  const int runs = kSanitized ? 1000 : 10000;
  for (int i = 0; i < runs; ++i) {
    const std::vector<float> out = run_encoder(ex);
    if (i % 97 == 0) {
      ASSERT_EQ(out, first) << "run " << i;  // bit for bit
    }
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const uint64_t host1 = resident_bytes(), device1 = dev().allocated_bytes();
  std::printf("soak: %d runs of the tiny motion encoder in %.1f s (%.2f ms each); host RSS %.1f -> %.1f MiB, "
              "device memory %.2f -> %.2f MiB\n",
              runs, s, 1000 * s / runs, host0 / 1048576.0, host1 / 1048576.0, device0 / 1048576.0, device1 / 1048576.0);
  EXPECT_EQ(device1, device0);
  if (!kSanitized) {
    EXPECT_LT(double(host1) - double(host0), 4.0 * 1048576) << "host memory grew";
  }
}

TEST_F(Reliability, TwoThreadsWithTheirOwnExecutorsOnOneDevice) {
  const engine::Graph ge = encoder(), gg = generator();
  std::vector<float> want_e, want_g;
  {
    engine::Executor e(dev(), ge, ops_, vmp::random_model_weight), g(dev(), gg, ops_, vmp::random_model_weight);
    want_e = run_encoder(e);
    want_g = run_generator(g);
  }
  // Each thread compiles its own executor (pipelines come from the device's shared, locked cache)
  // and runs it many times while the other does the same.
  std::vector<std::string> failures(2);
  auto work = [&](int which) {
    try {
      const engine::Graph& graph = which == 0 ? ge : gg;
      engine::Executor ex(dev(), graph, ops_, vmp::random_model_weight);
      for (int i = 0; i < 200; ++i) {
        const std::vector<float> out = which == 0 ? run_encoder(ex) : run_generator(ex);
        if (out != (which == 0 ? want_e : want_g)) {
          failures[which] = "run " + std::to_string(i) + " differs";
          return;
        }
      }
    } catch (const std::exception& e) {
      failures[which] = e.what();
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(failures[0], "");
  EXPECT_EQ(failures[1], "");
}

TEST_F(Reliability, OutOfMemoryDuringCompileIsCleanAndRecoverable) {
  const engine::Graph g = generator();
  const uint64_t before = dev().allocated_bytes();
  engine::FaultInjection f;
  f.memory_limit = before + 64 * 1024;  // the weights alone need more
  dev().set_faults(f);
  try {
    engine::Executor ex(dev(), g, ops_, vmp::random_model_weight);
    ADD_FAILURE() << "the compile should have run out of memory";
  } catch (const engine::Error& e) {
    EXPECT_TRUE(e.out_of_memory()) << e.what();
    EXPECT_NE(std::string(e.what()).find("out of device memory"), std::string::npos) << e.what();
  }
  EXPECT_EQ(dev().allocated_bytes(), before) << "a failed compile must free what it allocated";
  dev().set_faults({});
  engine::Executor ex(dev(), g, ops_, vmp::random_model_weight);
  engine::Executor ref(dev(), g, ops_, vmp::random_model_weight);
  EXPECT_EQ(run_generator(ex), run_generator(ref));
}

TEST_F(Reliability, AFailedSubmitIsReportedAndTheNextRunWorks) {
  const engine::Graph g = encoder();
  engine::Executor ex(dev(), g, ops_, vmp::random_model_weight);
  const std::vector<float> want = run_encoder(ex);
  ex.set_input("x", seeded(16 * 157, 1));  // uploads submit too: fail the run's own submit
  ex.set_input("key_padding", std::vector<float>(18, 0.f));
  engine::FaultInjection f;
  f.fail_submit_after = 0;
  dev().set_faults(f);
  try {
    ex.run();
    ADD_FAILURE() << "the run should have failed";
  } catch (const engine::Error& e) {
    EXPECT_NE(std::string(e.what()).find("vkQueueSubmit failed"), std::string::npos) << e.what();
  }
  dev().set_faults({});
  EXPECT_EQ(run_encoder(ex), want);
}

}  // namespace
