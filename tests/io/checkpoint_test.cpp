// Checkpoints read back: what was written comes back bit for bit, and an edited or damaged
// field is refused by its key path before anything uses it (a checkpoint is a file anyone can
// edit: output_every 0 once divided by zero, an empty BDF2 history was read past its end).
#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "malha/io/checkpoint.hpp"
#include "malha/io/mesh_io.hpp"

namespace malha::io {
namespace {

namespace fs = std::filesystem;

ProblemOptions bdf2_sheet() {
  ProblemOptions o;
  o.surface = GridSpec{GridKind::plane, 6, 6};
  o.integrator = IntegratorKind::implicit;
  o.time_scheme = TimeScheme::bdf2;  // a history with the previous state
  o.dt = 0.01;
  return o;
}

Checkpoint seven_steps_of_bdf2() {
  Simulation sim(build_problem(bdf2_sheet()));
  Checkpoint c;
  c.scene_file = "s.json";
  c.scene_text = "{}";
  c.dt = 0.01;
  c.steps_requested = 20;
  c.output_every = 3;
  c.step = 7;
  c.frames = 1 + 7 / 3;
  c.state = sim.problem().initial_state();
  sim.begin(c.state);
  for (int k = 0; k < 7; ++k) sim.advance(c.state);
  c.simulation = sim.snapshot();
  return c;
}

class Checkpoints : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (fs::temp_directory_path() / ("malha_checkpoint_" + std::to_string(::getpid()) + ".json")).string();
    write_checkpoint(path_, seven_steps_of_bdf2());
    text_ = read_file(path_);
  }
  void TearDown() override { fs::remove(path_); }
  // The message reading the checkpoint gives after `edit`.
  std::string refusal(const std::function<void(nlohmann::json&)>& edit) {
    nlohmann::json j = nlohmann::json::parse(text_);
    edit(j);
    write_file_atomically(path_, j.dump());
    try {
      read_checkpoint(path_);
    } catch (const InputError& e) {
      return e.what();
    }
    return "accepted";
  }
  std::string path_, text_;
};

TEST_F(Checkpoints, ComeBackBitForBit) {
  const Checkpoint a = seven_steps_of_bdf2();
  const Checkpoint b = read_checkpoint(path_);
  EXPECT_EQ(b.state.R, a.state.R);
  EXPECT_EQ(b.state.V, a.state.V);
  EXPECT_EQ(b.state.t, a.state.t);
  ASSERT_EQ(b.simulation.history.points.size(), a.simulation.history.points.size());
  ASSERT_FALSE(a.simulation.history.points.empty());
  for (std::size_t k = 0; k < a.simulation.history.points.size(); ++k)
    EXPECT_EQ(b.simulation.history.points[k], a.simulation.history.points[k]);
  EXPECT_EQ(b.simulation.steps, 7);
  EXPECT_EQ(b.frames, 3);
}

TEST_F(Checkpoints, RefuseEditedFieldsByTheirKeyPath) {
  using J = nlohmann::json;
  auto expect = [&](const std::function<void(J&)>& edit, const std::string& message) {
    const std::string got = refusal(edit);
    EXPECT_EQ(got.rfind(path_ + ": " + message, 0), 0u) << "got: " << got;
  };
  expect([](J& j) { j.erase("inputs"); }, "inputs: missing");
  expect([](J& j) { j["inputs"] = J::array({J{{"file", "mesh.obj"}, {"hash", "xyz"}}}); }, "inputs[0].hash: expected 16 hexadecimal digits");
  expect([](J& j) { j["inputs"] = J::array({J{{"hash", "0123456789abcdef"}}}); }, "inputs[0].file: missing");
  expect([](J& j) { j["output_every"] = 0; }, "output_every: outside 1..100000000");
  expect([](J& j) { j["output_every"] = -1; }, "output_every: outside 1..");
  expect([](J& j) { j["step"] = 1e300; }, "step: expected an integer");
  expect([](J& j) { j["step"] = 21; }, "step: outside 0..20");
  expect([](J& j) { j["frames"] = 1000000000000000LL; }, "frames: outside 1..3");
  expect([](J& j) { j["frames"] = 2; }, "frames: 2 for 7 steps of a frame every 3");
  expect([](J& j) { j["t"] = 0.5; }, "t: not the time of step 7");
  expect([](J& j) { j["dt"] = -0.01; }, "dt: expected a finite number >= 0");
  expect([](J& j) { j["R"] = J::array(); }, "R: expected 3 N finite numbers");
  expect([](J& j) { for (int k = 0; k < 3; ++k) j["V"].erase(j["V"].size() - 1); }, "V: 35 points for the state's 36");
  expect([](J& j) { j["V"].erase(j["V"].size() - 1); }, "V: expected 3 N finite numbers");
  expect([](J& j) { j["simulation"]["history"]["points"][0] = J::array({1.0, 2.0}); },
         "simulation.history.points.0: expected 3 N finite numbers");
  expect([](J& j) { j["simulation"]["statistics"]["active_solver"] = "nope"; },
         "simulation.statistics.active_solver: not a linear solver");
  expect([](J& j) { j["simulation"]["energy"]["kinetic"] = "1"; }, "simulation.energy.kinetic: expected a finite number");
  expect([](J& j) { j["simulation"].erase("steps"); }, "simulation.steps: missing");
  expect([](J& j) { j["malha_checkpoint"] = 1; }, "not a checkpoint this version of malha wrote");
}

// A history state may be empty in the file (not taken yet, or not kept: the paper scheme's
// factor state without a reused factor); the integrator that takes it up says whether it can.
// BDF2's four states are all there after a step, or none is: one emptied is refused.
TEST_F(Checkpoints, AHistoryStateEmptiedIsRefusedByTheIntegrator) {
  nlohmann::json j = nlohmann::json::parse(text_);
  j["simulation"]["history"]["points"][1] = nlohmann::json::array();
  write_file_atomically(path_, j.dump());
  const Checkpoint c = read_checkpoint(path_);
  Simulation sim(build_problem(bdf2_sheet()));
  try {
    sim.restore(c.simulation);
    ADD_FAILURE() << "a BDF2 history without its previous velocity was taken up";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("history does not fit this problem"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace malha::io
