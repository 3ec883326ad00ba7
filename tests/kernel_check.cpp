// SPDX-License-Identifier: MIT
#include "tests/kernel_check.h"

#include "engine/error.h"

#include "kernels/ops.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <random>
#include <sstream>

namespace vmp_test {

engine::Device& device() {
  static std::unique_ptr<engine::Device> d = [] {
    setenv("VMP_VALIDATE", "sync", /*overwrite=*/0);
    return std::make_unique<engine::Device>();
  }();
  return *d;
}

const engine::OpRegistry& ops() { return kernels::all_ops(); }

void DeviceTest::SetUp() { messages_at_start_ = device().validation_messages(); }

void DeviceTest::TearDown() {
  expect_no_validation_messages(device(), messages_at_start_);
}

::testing::AssertionResult compare(const std::vector<float>& got, const std::vector<float>& want, const Tol& tol,
                                   const std::string& what) {
  if (got.size() != want.size())
    return ::testing::AssertionFailure() << what << ": size " << got.size() << ", expected " << want.size();
  double err2 = 0, ref2 = 0;
  size_t bad = 0;
  std::ostringstream first;
  for (size_t i = 0; i < got.size(); ++i) {
    const float g = got[i], w = want[i];
    bool ok;
    if (std::isnan(w) || std::isnan(g))
      ok = std::isnan(w) && std::isnan(g);
    else if (std::isinf(w) || std::isinf(g))
      ok = g == w;
    else {
      const double d = double(g) - double(w);
      err2 += d * d;
      ref2 += double(w) * double(w);
      ok = std::fabs(d) <= tol.abs + tol.rel * std::fabs(double(w));
    }
    if (!ok && bad++ < 5) first << "\n  [" << i << "] got " << g << ", expected " << w;
  }
  const double nmse = ref2 > 0 ? err2 / ref2 : err2;
  if (bad || nmse > tol.nmse)
    return ::testing::AssertionFailure() << what << ": " << bad << " of " << got.size()
                                         << " elements outside |d| <= " << tol.abs << " + " << tol.rel
                                         << "|want|; nmse " << nmse << " (limit " << tol.nmse << ")" << first.str();
  return ::testing::AssertionSuccess();
}

std::vector<float> random_uniform(size_t n, uint32_t seed, float lo, float hi) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> dist(lo, hi);
  std::vector<float> v(n);
  for (float& x : v) x = dist(rng);
  return v;
}

DeviceTensor::DeviceTensor(const std::vector<float>& values, const std::string& label)
    : buffer_(device(), std::max<size_t>(values.size(), 1) * 4, engine::MemoryKind::device, label) {
  if (!values.empty()) device().upload(buffer_, 0, values.data(), values.size() * 4);
}

GuardedOutput::GuardedOutput(size_t n_floats, const std::string& label)
    : n_(n_floats),
      front_words_(std::max<size_t>(4, device().caps().min_storage_offset_alignment / 4)),
      buffer_(device(), (front_words_ + n_floats + kTailGuardWords) * 4, engine::MemoryKind::device, label) {
  std::vector<uint32_t> init(front_words_ + n_ + kTailGuardWords, kGuardPattern);
  for (size_t i = 0; i < n_; ++i) init[front_words_ + i] = kPoisonPattern;
  device().upload(buffer_, 0, init.data(), init.size() * 4);
}

engine::Binding GuardedOutput::binding() const { return buffer_.range(front_words_ * 4, std::max<size_t>(n_, 1) * 4); }

std::vector<float> GuardedOutput::download() const {
  std::vector<float> v(n_);
  if (n_) device().download(buffer_, front_words_ * 4, v.data(), n_ * 4);
  return v;
}

::testing::AssertionResult GuardedOutput::guards_intact() const {
  std::vector<uint32_t> all(front_words_ + n_ + kTailGuardWords);
  device().download(buffer_, 0, all.data(), all.size() * 4);
  for (size_t i = 0; i < front_words_; ++i)
    if (all[i] != kGuardPattern)
      return ::testing::AssertionFailure() << buffer_.label() << ": guard word " << i << " before the output was overwritten";
  for (size_t i = 0; i < kTailGuardWords; ++i)
    if (all[front_words_ + n_ + i] != kGuardPattern)
      return ::testing::AssertionFailure() << buffer_.label() << ": guard word " << i << " after the output (element "
                                           << n_ + i << ") was overwritten";
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult matches_reference(const OpCase& c, const DeviceOp& on_device, const ReferenceOp& reference) {
  std::vector<std::unique_ptr<DeviceTensor>> in;
  std::vector<engine::Binding> in_b, out_b;
  for (size_t i = 0; i < c.inputs.size(); ++i) {
    in.push_back(std::make_unique<DeviceTensor>(c.inputs[i], c.name + " input " + std::to_string(i)));
    in_b.push_back(in.back()->binding());
  }
  std::vector<std::unique_ptr<GuardedOutput>> out;
  for (size_t i = 0; i < c.output_sizes.size(); ++i) {
    out.push_back(std::make_unique<GuardedOutput>(c.output_sizes[i], c.name + " output " + std::to_string(i)));
    out_b.push_back(out.back()->binding());
  }
  {
    engine::Stream s(device());
    on_device(s, in_b, out_b);
    s.submit_and_wait();
  }
  Tensors want(c.output_sizes.size());
  for (size_t i = 0; i < want.size(); ++i) want[i].assign(c.output_sizes[i], 0.f);
  reference(c.inputs, want);
  for (size_t i = 0; i < out.size(); ++i) {
    auto r = compare(out[i]->download(), want[i], c.tol, c.name + " output " + std::to_string(i));
    if (!r) return r;
    auto g = out[i]->guards_intact();
    if (!g) return g << " (" << c.name << ")";
  }
  return ::testing::AssertionSuccess();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const engine::Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace vmp_test
