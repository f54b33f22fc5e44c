// Scene files: defaults, and errors that name the key's path.
#include <gtest/gtest.h>

#include "malha/io/scene.hpp"

namespace malha::io {
namespace {

std::string error_of(const std::string& text) {
  try {
    build_problem(parse_scene(text, "s.json"));
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, MinimalSceneTakesThePapersDefaults) {
  const Scene s = parse_scene(R"({"surface": {"kind": "plane"}})", "s.json");
  const ProblemOptions& o = s.problem;
  ASSERT_TRUE(std::holds_alternative<GridSpec>(o.surface));
  EXPECT_EQ(std::get<GridSpec>(o.surface).rows, 16);
  EXPECT_DOUBLE_EQ(o.material.eta[0], 0.3);
  EXPECT_DOUBLE_EQ(o.material.xi[0], 0.0);
  EXPECT_DOUBLE_EQ(o.dt, 0.03);
  EXPECT_DOUBLE_EQ(o.gravity[1], -9.8);
  EXPECT_EQ(o.constraints, ConstraintMethod::elimination);
  EXPECT_EQ(o.material.mass_lumping, MassLumping::area);
  EXPECT_FALSE(o.material.constant_beta.has_value());
  EXPECT_FALSE(o.solver.has_value()) << "auto";
  const std::shared_ptr<const Problem> p = build_problem(s);
  EXPECT_FALSE(p->elastic->has_bending()) << "xi = 0 builds no bending operators";
  EXPECT_EQ(p->integrator.solver, LinearSolverKind::cholmod_simplicial);
}

TEST(Scene, DurationSetsSteps) {
  EXPECT_EQ(parse_scene(R"({"surface": {}, "dt": 0.01, "duration": 2})", "s.json").steps, 200);
}

struct BadScene {
  const char* text;
  const char* message;
};

class BadScenes : public ::testing::TestWithParam<BadScene> {};

TEST_P(BadScenes, NameTheKeyPath) {
  const std::string msg = error_of(GetParam().text);
  EXPECT_NE(msg.find(GetParam().message), std::string::npos) << "got: " << msg;
  EXPECT_EQ(msg.rfind("s.json", 0), 0u) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    All, BadScenes,
    ::testing::Values(
        BadScene{R"({"surface": {}, "materail": {}})", "s.json: materail: unknown key"},
        // Keys the scene's integrator does not read (the paper's scheme is the default).
        BadScene{R"({"surface": {}, "time_scheme": "bdf2"})", "s.json: time_scheme: the paper integrator does not use it"},
        BadScene{R"({"surface": {}, "step_tolerance": 1e-9})", "step_tolerance: the paper integrator does not use it"},
        BadScene{R"({"surface": {}, "solver_error_per_second": 1e-4})",
                 "solver_error_per_second: the paper integrator does not use it"},
        BadScene{R"({"surface": {}, "integrator": "implicit", "step_tolerance": 1e-6, "solver_error_per_second": 1e-4})",
                 "solver_error_per_second: give step_tolerance or solver_error_per_second, not both"},
        BadScene{R"({"surface": {}, "integrator": "quasi_newton", "solver_error_per_second": 0})",
                 "solver_error_per_second: value 0 out of range"},
        BadScene{R"({"surface": {}, "integrator": "implicit", "initial_hessian": "newton"})",
                 "initial_hessian: the implicit integrator does not use it"},
        BadScene{R"({"surface": {}, "integrator": "quasi_newton", "linear_tolerance": 1e-9})",
                 "linear_tolerance: the quasi_newton integrator does not use it"},
        BadScene{R"({"surface": {}, "integrator": "explicit", "solver": "umfpack"})",
                 "solver: the explicit integrator does not use it"},
        BadScene{R"({"surface": {"rowz": 3}})", "surface.rowz: unknown key"},
        BadScene{R"({"surface": {}, "dt": "fast"})", "dt: expected a number"},
        BadScene{R"({"surface": {}, "dt": -1})", "dt: value -1 out of range"},
        BadScene{R"({"surface": {"rows": 1}})", "surface.rows: value 1 out of range"},
        // A size the grid kind does not use.
        BadScene{R"({"surface": {"kind": "cylinder", "length": 2}})",
                 "surface.length: a cylinder does not use it (its sizes: radius and height)"},
        BadScene{R"({"surface": {"kind": "plane", "radius": 2}})", "surface.radius: a plane does not use it"},
        BadScene{R"({"surface": {"kind": "sphere", "height": 2}})", "surface.height: a sphere does not use it"},
        BadScene{R"({"surface": {"kind": "torus", "width": 2}})", "surface.width: a torus does not use it"},
        BadScene{R"({"surface": {"kind": "cube"}})", "surface.kind: 'cube' is not one of"},
        BadScene{R"({"surface": {}, "material": {"eta": -0.3}})", "material.eta: must be >= 0"},
        BadScene{R"({"surface": {}, "material": {"xi": 0.1, "bending": "hinges"}})",
                 "s.json: material.bending: hinges belong to imported meshes"},
        BadScene{R"({"surface": {}, "clamp": [{"row": 16}]})", "s.json: clamp[0].row: 16 is outside the grid's 16 rows"},
        BadScene{R"({"surface": {}, "initial": {}, "initial_velocity": [0, 0, 0]})", "s.json: give the initial velocity once"},
        BadScene{R"({"surface": {}, "initial": {"velocity": {"per_node": [[0, 0, 0]]}}})",
                 "s.json: initial.velocity.per_node: has 1 velocities for 256 grid nodes"},
        BadScene{R"({"surface": {}, "initial": {"velocity": {"per_node": [[0, 0]]}}})",
                 "s.json: initial.velocity.per_node[0]: expected [x, y, z]"},
        BadScene{R"({"surface": {}, "initial": {"spin": 1}})", "s.json: initial.spin: unknown key"},
        BadScene{R"({"surface": {}, "initial": {"shape": 3}})", "s.json: initial.shape: expected a mesh file"},
        BadScene{R"({"surface": {}, "initial": {"angular_velocity": [0, 1]}})", "s.json: initial.angular_velocity: expected [x, y, z]"},
        BadScene{R"({"surface": {}, "clamp": [{"row": 0, "node": [0, 0]}]})", "s.json: clamp[0]: give either 'row': m or one node"},
        BadScene{R"({"surface": {}, "clamp": [{"row": 0, "path": [[0, 0, 0, 0]]}]})", "s.json: clamp[0].path: unknown key"},
        BadScene{R"({"surface": {}, "fixed": [{"node": [1, 3]}], "clamp": [{"row": 0}]})",
                 "s.json: clamp[0]: holds a vertex (19) that a fixed point already holds"},
        BadScene{R"({"surface": {}, "fixed": [{"node": [0, 0]}, {"node": [1]}]})", "fixed[1].node: expected [m, n]"},
        BadScene{R"({"surface": {}, "fixed": [{"node": [40, 0]}]})", "fixed[0].node: [40, 0] is outside"},
        BadScene{R"({"surface": {}, "fixed": [{"vertex": 1, "node": [0, 0]}]})", "fixed[0]: give exactly one of"},
        BadScene{R"({"surface": {}, "fixed": [{"node": [0, 0], "path": [[1, 0, 0, 0], [0.5, 0, 0, 0]]}]})",
                 "fixed[0].path[1]: keyframe times must increase"},
        BadScene{R"({"surface": {}, "constraints": "paper_rows", "solver": "cholmod-supernodal"})",
                 "solver: 'cholmod-supernodal' needs a symmetric matrix"},
        BadScene{R"({"surface": {}, "pressure": 1.0})", "pressure: a uniform pressure needs a closed surface"},
        BadScene{R"({"surface": {}, "output": {"formats": ["stl"]}})", "output.formats: each format must be"},
        BadScene{R"({"surface": {}, "steps": 10, "duration": 1})", "give 'steps' or 'duration', not both"},
        BadScene{R"([1, 2])", "the scene must be a JSON object"},
        BadScene{R"({"dt": 0.1})", "missing key 'surface'"}));

TEST(Scene, PerNodeFieldsReachRowsAndMasses) {
  // A 3 x 3 sheet twice as dense and twice as stiff on its n = 2 column.
  const std::shared_ptr<const Problem> s = build_problem(parse_scene(R"({"surface": {"rows": 3, "cols": 3},
    "material": {"density": {"per_node": [1, 1, 2, 1, 1, 2, 1, 1, 2]},
                 "eta": {"per_node": [0.3, 0.3, 0.6, 0.3, 0.3, 0.6, 0.3, 0.3, 0.6]}}})", "s.json"));
  const GridSurface& g = *s->grid;
  // Corner vertices have equal areas: mass follows density.
  EXPECT_NEAR(s->mass[g.vertex(0, 2).idx()], 2 * s->mass[g.vertex(0, 0).idx()], 1e-12);
  EXPECT_NEAR(s->elastic->stretch().eta().maxCoeff(), 0.6, 1e-12);
  EXPECT_NEAR(s->elastic->stretch().eta().minCoeff(), 0.3, 1e-12);
  EXPECT_EQ(error_of(R"({"surface": {"rows": 3, "cols": 3}, "material": {"density": {"per_node": [1, 2]}}})"),
            "s.json: material.density: per_node has 2 values for 9 grid nodes");
  EXPECT_NE(error_of(R"({"surface": {}, "material": {"density": {"per_node": [0]}}})").find("per_node[0] must be a number > 0"),
            std::string::npos);
}

TEST(Scene, MeshProblemsNameTheMeshFile) {
  std::string msg = error_of(R"({"surface": {"mesh": "no_such.obj"}})");
  EXPECT_EQ(msg.rfind("no_such.obj: cannot open", 0), 0u) << msg;
  const std::string mobius = std::string(MALHA_DATA_DIR) + "/mobius.off";
  msg = error_of(R"({"surface": {"mesh": ")" + mobius + R"("}})");
  EXPECT_EQ(msg.rfind(mobius + ": surface is not orientable", 0), 0u) << msg;
  msg = error_of(R"({"surface": {"kind": "sphere", "cols": 7}})");
  EXPECT_EQ(msg.rfind("s.json: surface: grid: a sphere needs", 0), 0u) << msg;
}

TEST(Scene, JsonSyntaxErrorsGiveTheLine) {
  const std::string msg = error_of("{\n  \"surface\": {},\n  \"dt\": 0.03,,\n}\n");
  EXPECT_EQ(msg.rfind("s.json:3: JSON syntax error", 0), 0u) << msg;
  // The same with CR-only line endings and a byte-order mark, which are read.
  EXPECT_EQ(error_of("\xEF\xBB\xBF{\r  \"surface\": {},\r  \"dt\": 0.03,,\r}\r").rfind("s.json:3: JSON syntax error", 0), 0u);
  EXPECT_EQ(error_of("\xEF\xBB\xBF{\r  \"surface\": {\"rows\": 3, \"cols\": 3},\r  \"dt\": 0.03\r}\r"), "");
}

TEST(Scene, MeshSurfaceResolvesBesideTheSceneAndWelds) {
  const Scene s = parse_scene(R"({"surface": {"mesh": "uv_sphere_seams.obj"}, "fixed": [{"vertex": 0}]})",
                              std::string(MALHA_DATA_DIR) + "/scene.json");
  const std::shared_ptr<const Problem> p = build_problem(s);
  EXPECT_TRUE(p->closed) << "the default weld closes the duplicated UV seams";
  EXPECT_EQ(p->mesh.num_vertices(), 86u);
  EXPECT_EQ(p->output_soup.num_vertices(), 117u) << "frames keep the file's vertex layout";
  EXPECT_TRUE(p->seam_pairs.empty());
}

}  // namespace
}  // namespace malha::io
