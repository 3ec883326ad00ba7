// SPDX-License-Identifier: MIT
// The test helper every kernel test uses: a shared validated device, seeded random inputs, guarded
// output buffers, and a comparison by normalized error plus a per-element abs/rel bound in which
// NaN and Inf positions must match.
#pragma once
#include <gtest/gtest.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/device.h"
#include "engine/op.h"
#include "engine/stream.h"

namespace vmp_test {

// One device for the whole test binary, opened with the validation layer on (VMP_VALIDATE=sync
// unless the environment says otherwise).
engine::Device& device();

// Every kernel registered as a graph op (kernels::register_ops), made once.
const engine::OpRegistry& ops();

// No validation message since `at_start`, on anything that counts them (engine::Device, vmp::Session):
// the check every device test ends with.
template <class Counter>
void expect_no_validation_messages(const Counter& c, uint64_t at_start = 0) {
  const uint64_t now = c.validation_messages();
  EXPECT_EQ(now, at_start) << "the validation layer reported " << (now - at_start)
                           << " message(s); last: " << c.last_validation_message();
}

// Base fixture for every test that touches the device: fails the test if the validation layer
// reported anything while it ran.
class DeviceTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;
  engine::Device& dev() { return device(); }

 private:
  uint64_t messages_at_start_ = 0;
};

struct Tol {
  double nmse = 1e-10;  // sum (got - want)^2 / sum want^2, i.e. 1e-5 normalized RMS error
  double abs = 1e-5;    // each element: |got - want| <= abs + rel * |want|
  double rel = 1e-5;
};

::testing::AssertionResult compare(const std::vector<float>& got, const std::vector<float>& want, const Tol& tol,
                                   const std::string& what = "output");

std::vector<float> random_uniform(size_t n, uint32_t seed, float lo = -1.f, float hi = 1.f);

// The message of the engine::Error that f throws, "" if it throws none.
std::string error_of(const std::function<void()>& f);

// An input tensor uploaded to the device.
class DeviceTensor {
 public:
  explicit DeviceTensor(const std::vector<float>& values, const std::string& label = "input");
  engine::Binding binding() const { return buffer_.all(); }
  const engine::Buffer& buffer() const { return buffer_; }

 private:
  engine::Buffer buffer_;
};

// An output buffer with guard words before and after the bound range, and the range itself poisoned
// with NaN, so an out-of-bounds write or an element the kernel never wrote fails the comparison.
class GuardedOutput {
 public:
  static constexpr uint32_t kGuardPattern = 0x5EADBEEF;
  static constexpr uint32_t kPoisonPattern = 0x7FA5A5A5;  // a NaN
  static constexpr size_t kTailGuardWords = 64;

  explicit GuardedOutput(size_t n_floats, const std::string& label = "output");
  engine::Binding binding() const;
  // The whole buffer including guards (for tests of the guard mechanism itself).
  engine::Binding binding_with_guards() const { return buffer_.all(); }
  size_t size() const { return n_; }
  std::vector<float> download() const;
  ::testing::AssertionResult guards_intact() const;

 private:
  size_t n_;
  size_t front_words_;
  engine::Buffer buffer_;
};

using Tensors = std::vector<std::vector<float>>;
using DeviceOp = std::function<void(engine::Stream&, const std::vector<engine::Binding>& inputs,
                                    const std::vector<engine::Binding>& outputs)>;
using ReferenceOp = std::function<void(const Tensors& inputs, Tensors& outputs)>;

struct OpCase {
  std::string name;  // printed on failure: put the shape and parameters in it
  Tensors inputs;
  std::vector<size_t> output_sizes;
  Tol tol;
};

// Runs the op on the device (one submission) and on the CPU reference; compares every output and
// checks every output's guards.
::testing::AssertionResult matches_reference(const OpCase& c, const DeviceOp& on_device, const ReferenceOp& reference);

}  // namespace vmp_test
