// Hostile input to the core (docs/reliability.md): the scenario text form accepts only
// what its writer writes, the state reader refuses every corrupt length or shape, and a
// non-finite estimator is divergence for every method.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "scenarios.hpp"
#include "snnctrl/closed_loop.hpp"
#include "snnctrl/loop_rules.hpp"
#include "snnctrl/methods.hpp"
#include "snnctrl/scenario_io.hpp"
#include "snnctrl/state_buffer.hpp"

using namespace snnctrl;

namespace {

std::string replace_line(const std::string& text, const std::string& key, const std::string& line) {
  const size_t at = text.find("\n" + key + " ");
  EXPECT_NE(at, std::string::npos) << key;
  const size_t end = text.find('\n', at + 1);
  return text.substr(0, at + 1) + line + text.substr(end);
}

void expect_refused(const std::string& text, const std::string& why) {
  EXPECT_THROW(scenario_from_text(text), InvalidArgument) << why;
}

}  // namespace

TEST(ScenarioText, NamesWithNewlinesSpacesAndQuotesRoundTripAndInjectNothing) {
  Scenario s = fixtures::workbench();
  s.name = "demo\nsilencing 0.5 0.9 0\n\"quoted\" \\ back\tslash";
  const std::string text = scenario_to_text(s);
  const Scenario back = scenario_from_text(text);
  EXPECT_EQ(back.name, s.name);
  EXPECT_TRUE(back.network.silencing.empty());  // the injected line stayed inside the string
  EXPECT_EQ(scenario_to_text(back), text);
}

TEST(ScenarioText, RefusesWhatTheWriterDoesNotWrite) {
  const std::string text = scenario_to_text(fixtures::workbench());
  ASSERT_NO_THROW(scenario_from_text(text));
  expect_refused("# snnctrl scenario v1\n" + text.substr(text.find('\n') + 1), "old header");
  expect_refused(text + "silencing 0.5 0.9 0 extra\n", "silencing with a stray token");
  expect_refused(text + "network.N 10\n", "a key twice");
  expect_refused(text + "unknown.key 1\n", "an unknown key");
  expect_refused(text + "\n", "an empty line");
  expect_refused(text + "# comment\n", "a comment");
  expect_refused(text.substr(0, text.size() - 1), "no final newline");
  expect_refused(replace_line(text, "network.N", "network.N 1e3"), "an integer as a float");
  expect_refused(replace_line(text, "network.N", "network.N 2147483648"), "an int beyond 32 bits");
  expect_refused(replace_line(text, "network.N", "network.N 99999999999999999999"), "beyond 64 bits");
  expect_refused(replace_line(text, "network.N", "network.N 60 61"), "two values");
  expect_refused(replace_line(text, "network.N", "network.N  60"), "two spaces");
  expect_refused(replace_line(text, "dt", "dt 0x1p-7"), "a hex float");
  expect_refused(replace_line(text, "dt", "dt 0.0100"), "a number not in the writer's form");
  expect_refused(replace_line(text, "name", "name demo"), "an unquoted string");
  expect_refused(replace_line(text, "name", "name \"demo"), "an unterminated string");
  expect_refused(replace_line(text, "name", "name \"a\\nb\""), "an escape the writer does not use");
  expect_refused(replace_line(text, "A", "A 9223372036854775807 2 0 1 0 0"), "a matrix whose size overflows");
  expect_refused(replace_line(text, "A", "A 2 2 0 1 0"), "a matrix with too few entries");
  expect_refused(replace_line(text, "A", "A -2 -2 0 1 0 0"), "negative sizes");
}

TEST(ScenarioText, SilencingLinesAreChecked) {
  Scenario s = fixtures::workbench();
  s.network.silencing.push_back({0.5, 0.0, {1, 2}});
  const std::string text = scenario_to_text(s);
  ASSERT_EQ(scenario_from_text(text).network.silencing.size(), 1u);
  const std::string line = "silencing 0.5 0 2 1 2";
  ASSERT_NE(text.find(line), std::string::npos);
  auto with = [&](const std::string& other) {
    std::string t = text;
    return t.replace(t.find(line), line.size(), other);
  };
  expect_refused(with("silencing 0.5 0 3 1 2"), "count larger than the list");
  expect_refused(with("silencing 0.5 0 18446744073709551615 1 2"), "count beyond 64 bits");
  expect_refused(with("silencing 0.5 0 2 1 4294967297"), "neuron beyond 32 bits");
}

TEST(StateBuffer, CorruptLengthsAndShapesAreRefused) {
  ByteWriter w;
  w.raw(static_cast<std::int64_t>(1) << 61);  // rows * cols * 8 overflows 64 bits
  w.raw(static_cast<std::int64_t>(8));
  w.put(1.0);
  {
    ByteReader r(w.bytes().data(), w.bytes().size());
    Mat m;
    EXPECT_THROW(r.get(m), InvalidArgument);
  }
  ByteWriter v;
  v.put(Vec::Ones(3).eval());
  {
    ByteReader r(v.bytes().data(), v.bytes().size());
    Vec out;
    EXPECT_THROW(r.get_like(out, Vec::Zero(2).eval(), "x"), InvalidArgument);  // wrong size
  }
  ByteWriter nan;
  nan.put(Vec::Constant(2, std::numeric_limits<double>::quiet_NaN()).eval());
  {
    ByteReader r(nan.bytes().data(), nan.bytes().size());
    Vec out;
    EXPECT_THROW(r.get_like(out, Vec::Zero(2).eval(), "x"), InvalidArgument);  // not finite
  }
  ByteWriter list;
  list.raw(std::numeric_limits<std::int64_t>::max());
  {
    ByteReader r(list.bytes().data(), list.bytes().size());
    std::vector<int> out;
    EXPECT_THROW(r.get(out), InvalidArgument);
  }
  ByteWriter zero;
  zero.raw(std::array<std::uint64_t, 4>{});
  {
    ByteReader r(zero.bytes().data(), zero.bytes().size());
    std::array<std::uint64_t, 4> st{};
    EXPECT_THROW(r.get_rng(st, "rng"), InvalidArgument);
  }
}

TEST(StateBuffer, ControllerStatesOfTheWrongShapeAreRefused) {
  const Scenario s = fixtures::workbench(50, 40);
  for (const auto& m : method_registry()) {
    auto a = make_controller(s, m.name, 1);
    ByteWriter w;
    a->save(w);
    auto b = make_controller(s, m.name, 2);
    {
      ByteReader r(w.bytes().data(), w.bytes().size());
      ASSERT_NO_THROW(b->load(r)) << m.name;
    }
    Scenario bigger = s;
    bigger.network.N = 41;
    auto c = make_controller(bigger, m.name, 1);
    ByteReader r(w.bytes().data(), w.bytes().size());
    if (c->network()) EXPECT_THROW(c->load(r), InvalidArgument) << m.name;  // N = 40 into N = 41
  }
}

TEST(Divergence, ANonFiniteMeasurementOrEstimateIsDivergenceForEveryMethod) {
  const Scenario s = fixtures::workbench(50, 40);
  for (const auto& m : method_registry()) {
    auto c = make_controller(s, m.name, 0);
    long where = -1;
    Vec z = Vec::Zero(1);
    EXPECT_EQ(estimator_divergence(*c, z, &where), nullptr) << m.name;
    z(0) = std::numeric_limits<double>::infinity();
    const char* why = estimator_divergence(*c, z, &where);
    ASSERT_NE(why, nullptr) << m.name;
    EXPECT_EQ(std::string(why), "measurement z is not finite");
    EXPECT_EQ(where, 0);
    // the update with that z poisons the estimator or its covariance: the engine's check sees it
    try {
      c->update(z, Vec::Zero(1), Vec::Zero(2), 1);
    } catch (const SimulationDiverged&) {
      continue;  // the network's own cap saw it first
    }
    EXPECT_NE(estimator_divergence(*c, Vec::Zero(1), &where), nullptr) << m.name << ": inf z left no trace";
  }
}

TEST(Divergence, ANegativeVarianceIsDivergence) {
  const Scenario s = fixtures::workbench(50, 40);
  auto c = make_controller(s, "lqg", 0);
  long where = -1;
  const Vec z = Vec::Zero(1), xhat = Vec::Zero(2);
  Vec p_diag(2);
  p_diag << 0.1, 0.0;
  EXPECT_EQ(estimator_divergence(*c, z, xhat, p_diag, &where), nullptr);  // zero is a variance
  p_diag(1) = -1e-300;
  const char* why = estimator_divergence(*c, z, xhat, p_diag, &where);
  ASSERT_NE(why, nullptr);
  EXPECT_EQ(std::string(why), "estimator covariance P has a negative variance (lost positive semidefiniteness)");
  EXPECT_EQ(where, 1);
}

TEST(Memory, ARunThatCannotFitIsRefusedWithTheEstimate) {
  Scenario s = fixtures::workbench(1000, 40);
  EXPECT_GT(run_memory_bytes(s), 8.0 * 1000 * 10);
  s.steps = 100000000000L;  // 10^11 steps: terabytes of records
  try {
    check_run_memory(s);
    ADD_FAILURE() << "not refused";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("GB of memory"), std::string::npos) << e.what();
  }
}

TEST(LoopRules, DistinctNeuronsCountsEachNeuronOnce) {
  EXPECT_EQ(distinct_neurons({}), 0);
  EXPECT_EQ(distinct_neurons({4}), 1);
  EXPECT_EQ(distinct_neurons({0, 3, 7, 200}), 4);       // increasing (paper-code steps)
  EXPECT_EQ(distinct_neurons({5, 2, 5, 9, 2, 2}), 3);   // repeats in any order (impulse steps)
  EXPECT_EQ(distinct_neurons({1, 1}), 1);
  EXPECT_EQ(distinct_neurons({3, 2, 1}), 3);
  EXPECT_DOUBLE_EQ(active_fraction(distinct_neurons({5, 2, 5}), 8), 0.25);
}

TEST(LoopRules, DistinctNeuronsForgetsEarlierCalls) {
  // The per-thread bits of one call must not count (or hide) a neuron in the next.
  EXPECT_EQ(distinct_neurons({7, 7, 3}), 2);
  EXPECT_EQ(distinct_neurons({7, 3, 7, 3}), 2);
  EXPECT_EQ(distinct_neurons({999999, 2, 999999, 5}), 3);  // a large index grows the bit set
  EXPECT_EQ(distinct_neurons({2, 2}), 1);
  std::vector<int> many;  // against a sort, on lists with repeats in many orders
  std::uint64_t state = 12345;
  for (int call = 0; call < 200; ++call) {
    many.clear();
    const int length = 2 + call % 60;
    for (int j = 0; j < length; ++j) {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      many.push_back(static_cast<int>((state >> 33) % (1 + call % 40)));
    }
    std::vector<int> sorted = many;
    std::sort(sorted.begin(), sorted.end());
    const int expected = static_cast<int>(std::unique(sorted.begin(), sorted.end()) - sorted.begin());
    EXPECT_EQ(distinct_neurons(many), expected) << "call " << call;
  }
}
