// SPDX-License-Identifier: MIT
// The graph executor on random DAGs of real kernels: hazard-tracked barriers give exactly what a
// barrier after every node gives; both match a CPU evaluation of the same DAG; runs repeat; errors
// surface at compile time.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "engine/error.h"
#include "engine/executor.h"
#include "engine/safetensors.h"
#include "kernels/activation.h"
#include "kernels/gemm.h"
#include "kernels/layernorm.h"
#include "kernels/ops.h"
#include "kernels/scaled_add.h"
#include "kernels/softmax.h"
#include "tests/kernel_check.h"

namespace {

using engine::Graph;
using engine::TensorId;

struct RandomDag {
  Graph graph;
  std::map<std::string, std::vector<float>> weights;
  std::vector<std::string> inputs, outputs;
  uint32_t R = 0, C = 0;
};

// Every tensor is [R, C]; nodes draw their inputs from everything defined so far.
RandomDag make_dag(uint32_t seed, int nodes) {
  std::mt19937 rng(seed);
  RandomDag d;
  d.R = 1 + rng() % 9;
  const uint32_t widths[] = {4, 6, 12, 20};
  d.C = widths[rng() % 4];
  std::vector<TensorId> live;
  const int n_in = 1 + rng() % 3;
  for (int i = 0; i < n_in; ++i) {
    d.inputs.push_back("in" + std::to_string(i));
    live.push_back(d.graph.input(d.inputs.back(), {d.R, d.C}));
  }
  auto pick = [&] { return live[rng() % live.size()]; };
  std::vector<bool> read(64 + nodes * 4, false);
  for (int k = 0; k < nodes; ++k) {
    const std::string name = "t" + std::to_string(k);
    TensorId out = d.graph.tensor(name, {d.R, d.C});
    engine::Attributes a;
    const int kind = rng() % (d.C % 4 == 0 ? 6 : 5);  // layernorm needs C % 4 == 0
    TensorId x = pick();
    read[x.index] = true;
    switch (kind) {
      case 0: {
        TensorId y = pick();
        read[y.index] = true;
        a.numbers = {{"alpha", 0.5}, {"beta", -0.75}};
        d.graph.add("scaled_add", {x, y}, {out}, a);
        break;
      }
      case 1: d.graph.add("copy", {x}, {out}); break;
      case 2:
        a.strings = {{"act", rng() % 2 ? "gelu" : "leaky"}};
        a.numbers = {{"gain", 1.4142135}};
        d.graph.add("activation", {x}, {out}, a);
        break;
      case 3: {
        const std::string w = "w" + std::to_string(k), b = "b" + std::to_string(k);
        d.weights[w] = vmp_test::random_uniform(size_t(d.C) * d.C, seed * 100 + k, -0.4f, 0.4f);
        d.weights[b] = vmp_test::random_uniform(d.C, seed * 100 + k + 50);
        std::vector<TensorId> ins = {x, d.graph.weight(w, {d.C, d.C}), d.graph.weight(b, {d.C})};
        if (rng() % 2) {
          TensorId r = pick();
          read[r.index] = true;
          ins.push_back(r);
          a.numbers["residual"] = 1;
        }
        if (rng() % 2) a.strings["act"] = "gelu";
        d.graph.add("linear", ins, {out}, a);
        break;
      }
      case 4: d.graph.add("softmax", {x}, {out}); break;
      default: {
        const std::string g = "g" + std::to_string(k), be = "be" + std::to_string(k);
        d.weights[g] = vmp_test::random_uniform(d.C, seed * 100 + k + 70, 0.5f, 1.5f);
        d.weights[be] = vmp_test::random_uniform(d.C, seed * 100 + k + 80);
        d.graph.add("layernorm", {x, d.graph.weight(g, {d.C}), d.graph.weight(be, {d.C})}, {out});
      }
    }
    live.push_back(out);
  }
  // Outputs: the last tensor, plus any intermediate nobody reads.
  for (const auto& t : d.graph.tensors())
    if (t.role == engine::Role::intermediate && (!read[d.graph.find(t.name).index] || t.name == "t" + std::to_string(nodes - 1))) {
      d.graph.mark_output(d.graph.find(t.name));
      d.outputs.push_back(t.name);
    }
  return d;
}

// The same DAG on the CPU references.
std::map<std::string, std::vector<float>> evaluate(const RandomDag& d, const std::map<std::string, std::vector<float>>& in) {
  std::map<std::string, std::vector<float>> v = in;
  for (auto& w : d.weights) v[w.first] = w.second;
  const size_t n = size_t(d.R) * d.C;
  for (const engine::Node& node : d.graph.nodes()) {
    auto arg = [&](size_t i) -> const std::vector<float>& { return v.at(d.graph.desc(node.inputs[i]).name); };
    std::vector<float> out(n);
    if (node.op == "scaled_add") {
      kernels::scaled_add_ref(arg(0).data(), arg(1).data(), out.data(), n, 0.5f, -0.75f);
    } else if (node.op == "copy") {
      out = arg(0);
    } else if (node.op == "activation") {
      kernels::Epilogue e;
      e.act = node.attrs.string("act", "") == "gelu" ? kernels::Activation::gelu : kernels::Activation::leaky_gain;
      e.gain = 1.4142135f;
      kernels::activation_ref(arg(0).data(), out.data(), n, e);
    } else if (node.op == "linear") {
      kernels::GemmShape sh;
      sh.M = d.R;
      sh.N = d.C;
      sh.K = d.C;
      kernels::Epilogue e;
      if (node.attrs.string("act", "") == "gelu") e.act = kernels::Activation::gelu;
      const bool res = node.attrs.number("residual", 0) != 0;
      const uint32_t zero[3] = {0, 0, 0};
      kernels::gemm_ref(sh, {arg(0).data(), 0, d.C, {0, 0, 0}}, {arg(1).data(), 0, d.C, {0, 0, 0}}, out.data(), 0, d.C,
                        zero, arg(2).data(), res ? arg(3).data() : nullptr, e);
    } else if (node.op == "softmax") {
      kernels::softmax_ref(arg(0).data(), out.data(), d.R, d.C, d.C, 1.f, nullptr, 1, 0);
    } else {
      kernels::LayerNormArgs a;
      a.rows = d.R;
      a.C = d.C;
      kernels::layernorm_ref(a, arg(0).data(), nullptr, arg(1).data(), arg(2).data(), out.data());
    }
    v[d.graph.desc(node.outputs[0]).name] = out;
  }
  return v;
}

engine::WeightSource from_map(const std::map<std::string, std::vector<float>>& w) {
  return [&w](const engine::TensorDesc& d) {
    auto it = w.find(d.name);
    if (it == w.end()) VMP_FAIL("weight '" + d.name + "' is missing");
    return it->second;
  };
}

class ExecutorTest : public vmp_test::DeviceTest {};

TEST_F(ExecutorTest, RandomDagsMatchFullBarriersAndTheCpu) {
  uint32_t total_nodes = 0, total_barriers = 0;
  for (uint32_t seed = 1; seed <= 40; ++seed) {
    RandomDag d = make_dag(seed, 3 + seed % 12);
    std::map<std::string, std::vector<float>> in;
    for (const auto& name : d.inputs) in[name] = vmp_test::random_uniform(size_t(d.R) * d.C, seed * 7 + in.size());
    engine::Executor tracked(dev(), d.graph, vmp_test::ops(), from_map(d.weights));
    engine::ExecutorOptions full;
    full.full_barriers = true;
    engine::Executor reference(dev(), d.graph, vmp_test::ops(), from_map(d.weights), full);
    for (auto* ex : {&tracked, &reference}) {
      for (const auto& kv : in) ex->set_input(kv.first, kv.second);
      ex->run();
    }
    const auto cpu = evaluate(d, in);
    for (const auto& name : d.outputs) {
      const auto a = tracked.output(name), b = reference.output(name);
      EXPECT_EQ(a, b) << "seed " << seed << " output " << name << ": hazard-tracked barriers changed the result";
      vmp_test::Tol tol;
      tol.abs = tol.rel = 1e-4;  // chains of up to 14 fp32 ops
      tol.nmse = 1e-8;
      EXPECT_TRUE(vmp_test::compare(a, cpu.at(name), tol, "seed " + std::to_string(seed) + " " + name));
    }
    EXPECT_LE(tracked.plan().peak, tracked.plan().total);
    total_nodes += static_cast<uint32_t>(d.graph.nodes().size());
    total_barriers += tracked.barriers();
  }
  // Independent branches share barrier-free stretches: tracking must save some barriers.
  EXPECT_LT(total_barriers, total_nodes);
}

TEST_F(ExecutorTest, RunsRepeatAndInputsCanChange) {
  RandomDag d = make_dag(77, 10);
  engine::Executor ex(dev(), d.graph, vmp_test::ops(), from_map(d.weights));
  std::map<std::string, std::vector<float>> in;
  for (const auto& name : d.inputs) in[name] = vmp_test::random_uniform(size_t(d.R) * d.C, 5 + in.size());
  for (const auto& kv : in) ex.set_input(kv.first, kv.second);
  ex.run();
  const auto first = ex.output(d.outputs[0]);
  for (int i = 0; i < 100; ++i) {
    ex.run();
    ASSERT_EQ(ex.output(d.outputs[0]), first) << "run " << i;
  }
  for (auto& kv : in) {
    kv.second = vmp_test::random_uniform(kv.second.size(), 999 + kv.first.size());
    ex.set_input(kv.first, kv.second);
  }
  ex.run();
  vmp_test::Tol tol;
  tol.abs = tol.rel = 1e-4;
  tol.nmse = 1e-8;
  EXPECT_TRUE(vmp_test::compare(ex.output(d.outputs[0]), evaluate(d, in).at(d.outputs[0]), tol));
}

Graph linear_graph(uint32_t in, uint32_t out) {
  Graph g;
  TensorId x = g.input("x", {3, in});
  TensorId y = g.tensor("y", {3, out});
  g.add("linear", {x, g.weight("fc.weight", {out, in}), g.weight("fc.bias", {out})}, {y}, {}, "fc");
  g.mark_output(y);
  return g;
}

TEST_F(ExecutorTest, MissingOrMisshapedWeightsFailAtCompile) {
  const std::string path = testing::TempDir() + "/vmp_exec_weights.safetensors";
  engine::write_safetensors(path, {{"fc.weight", {8, 5}, std::vector<float>(40, 0.1f)}, {"fc.bias", {8}, std::vector<float>(8, 0.f)}}, {});
  engine::SafetensorsFile file(path);
  auto error_of = [&](const Graph& g) {
    try {
      engine::Executor ex(dev(), g, vmp_test::ops(), engine::safetensors_weights(file));
    } catch (const engine::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error_of(linear_graph(5, 8)), "");
  const std::string shape = error_of(linear_graph(6, 8));
  EXPECT_NE(shape.find("'fc.weight' has shape [8, 5], expected [8, 6]"), std::string::npos) << shape;
  Graph missing;
  TensorId x = missing.input("x", {3, 5});
  TensorId y = missing.tensor("y", {3, 8});
  missing.add("linear", {x, missing.weight("other.weight", {8, 5})}, {y});
  missing.mark_output(y);
  const std::string miss = error_of(missing);
  EXPECT_NE(miss.find("'other.weight' is missing"), std::string::npos) << miss;
  std::remove(path.c_str());
}

TEST_F(ExecutorTest, BadShapesAndUnknownOpsFailAtCompileNamingTheNode) {
  Graph g;
  TensorId x = g.input("x", {2, 8});
  TensorId y = g.tensor("y", {2, 12});
  g.add("scaled_add", {x, x}, {y}, {}, "mix");
  g.mark_output(y);
  try {
    engine::Executor ex(dev(), g, vmp_test::ops(), from_map({}));
    ADD_FAILURE();
  } catch (const engine::Error& e) {
    EXPECT_NE(std::string(e.what()).find("node mix (scaled_add)"), std::string::npos) << e.what();
  }
  Graph u;
  TensorId a = u.input("a", {4});
  TensorId b = u.tensor("b", {4});
  u.add("conv3d", {a}, {b});
  u.mark_output(b);
  EXPECT_THROW(engine::Executor(dev(), u, vmp_test::ops(), from_map({})), engine::Error);
  EXPECT_THROW(u.add("copy", {b}, {a}), engine::Error);  // writing an input
}

// Each op declares its attribute keys: a misspelled key, or a key of the wrong kind, fails the
// compile naming the node, instead of running with the default.
TEST_F(ExecutorTest, UnknownOrMistypedAttributesFailAtCompile) {
  auto compile_error = [&](const std::string& op, engine::Attributes attrs, bool unary) {
    Graph g;
    TensorId x = g.input("x", {2, 8});
    TensorId y = g.tensor("y", {2, 8});
    g.add(op, unary ? std::vector<TensorId>{x} : std::vector<TensorId>{x, x}, {y}, attrs, "n1");
    g.mark_output(y);
    try {
      engine::Executor ex(dev(), g, vmp_test::ops(), from_map({}));
    } catch (const engine::Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  engine::Attributes good;
  good.numbers["alpha"] = 2;
  EXPECT_EQ(compile_error("scaled_add", good, false), "");
  engine::Attributes misspelled;
  misspelled.numbers["alhpa"] = 2;
  EXPECT_EQ(compile_error("scaled_add", misspelled, false),
            "node n1 (scaled_add): unknown attribute 'alhpa' (scaled_add takes alpha, beta, act (text))");
  engine::Attributes text_as_number;
  text_as_number.numbers["act"] = 1;
  EXPECT_EQ(compile_error("activation", text_as_number, true), "node n1 (activation): attribute 'act' is text, given a number");
  engine::Attributes number_as_text;
  number_as_text.strings["slope"] = "0.1";
  EXPECT_EQ(compile_error("activation", number_as_text, true), "node n1 (activation): attribute 'slope' is a number, given text");
  engine::Attributes none;
  none.numbers["alpha"] = 1;
  EXPECT_EQ(compile_error("copy", none, true), "node n1 (copy): unknown attribute 'alpha' (copy takes no attributes)");
}

TEST_F(ExecutorTest, ProfileTableListsEveryNode) {
  RandomDag d = make_dag(5, 6);
  engine::ExecutorOptions o;
  o.profile = true;
  engine::Executor ex(dev(), d.graph, vmp_test::ops(), from_map(d.weights), o);
  for (const auto& name : d.inputs) ex.set_input(name, vmp_test::random_uniform(size_t(d.R) * d.C, 3));
  ex.run();
  const std::string table = ex.profile_table();
  for (const auto& n : d.graph.nodes()) EXPECT_NE(table.find(n.name), std::string::npos) << table;
  EXPECT_EQ(ex.profile().size(), d.graph.nodes().size());
}

TEST_F(ExecutorTest, InputsAreChecked) {
  Graph g = linear_graph(5, 8);
  std::map<std::string, std::vector<float>> w = {{"fc.weight", std::vector<float>(40, 0.f)}, {"fc.bias", std::vector<float>(8, 0.f)}};
  engine::Executor ex(dev(), g, vmp_test::ops(), from_map(w));
  EXPECT_THROW(ex.set_input("x", std::vector<float>(14)), engine::Error);      // wrong count
  EXPECT_THROW(ex.set_input("y", std::vector<float>(24)), engine::Error);      // not an input
  std::vector<float> nan(15, 0.f);
  nan[3] = std::nanf("");
  EXPECT_THROW(ex.set_input("x", nan), engine::Error);                          // NaN
  EXPECT_THROW(ex.output("y"), engine::Error);                                  // before run
}

}  // namespace
