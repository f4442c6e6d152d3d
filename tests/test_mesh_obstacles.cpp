// Mesh (3D, OBJ and STL files) and polygon (2D) obstacles: a box given as a mesh behaves as the analytic
// box, no particle passes a sloped mesh wall, mesh walls hold a tank at rest at rest density, and every kind
// of bad mesh or polygon is refused with a message naming the obstacle, the file and what is wrong.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "boundaries/mesh_obstacle_jacobson2013.h"
#include "scene/mesh_file.h"
#include "scene/scene.h"
#include "simulation.h"
#include "test_validation_common.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using namespace rivulet;
using namespace rivulet_validation;

const std::string kCube = std::string(RIVULET_TEST_DATA_DIR) + "/unit_cube.obj";

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

/// A directory of its own for one test's files.
std::string temp_dir(const std::string& name) {
    const fs::path dir = fs::temp_directory_path() / ("rivulet_mesh_" + name);
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

void write_file(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

/// A mesh obstacle: the unit cube scaled to [min, max].
ObstacleDef cube_mesh(const Vec3d& min, const Vec3d& max) {
    ObstacleDef o;
    o.shape = "mesh";
    o.file = kCube;
    o.mesh = read_mesh_file(kCube);
    o.scale = {max[0] - min[0], max[1] - min[1], max[2] - min[2]};
    o.translation = min;
    return o;
}

ObstacleDef box(const Vec3d& min, const Vec3d& max) {
    ObstacleDef o;
    o.shape = "box";
    o.min = min;
    o.max = max;
    return o;
}

/// A small valid 3D scene (spacing 2 cm in a 0.4 m box) whose obstacles the bad-mesh tests replace.
Json base_scene_3d() {
    return Json::parse(R"({
      "version": 1, "description": "mesh test", "dimension": 3, "particle_spacing": 0.02,
      "domain": {"min": [0, 0, 0], "max": [0.4, 0.4, 0.4]},
      "fluid_blocks": [{"min": [0, 0, 0], "max": [0.1, 0.2, 0.1]}],
      "obstacles": [{"shape": "mesh", "file": "m.obj", "scale": [0.1, 0.1, 0.1], "translation": [0.2, 0, 0.2]}]
    })");
}

/// The SceneError of loading `scene` written as DIR/scene.json ("" when it loads).
std::string load_error(const Json& scene, const std::string& dir) {
    write_file(dir + "/scene.json", scene.dump(2));
    try {
        load_scene(dir + "/scene.json");
    } catch (const SceneError& e) {
        return e.what();
    }
    return "";
}

/// The unit cube's OBJ text with its face lines changed by `edit` (line index 0..11 of "f" lines).
std::string cube_text(const std::vector<std::pair<int, std::string>>& edit = {}) {
    std::ifstream in(kCube);
    std::string line, out;
    int face = 0;
    while (std::getline(in, line)) {
        if (line.rfind("f ", 0) == 0) {
            for (const auto& [k, replacement] : edit)
                if (k == face) line = replacement;
            ++face;
        }
        out += line + "\n";
    }
    return out;
}

/// A 3D dam break (a = 0.146 m at a/10, 2000 particles) against `obstacle` on the floor.
SimulationDef dam_break_onto(const ObstacleDef& obstacle) {
    SimulationDef def = dam_break_3d(0.146, 10, 0.35);
    def.fluid.viscosity.model = "artificial";
    def.fluid.viscosity.alpha = 0.02;
    def.obstacles = {obstacle};
    return def;
}

}  // namespace

TEST(MeshObstacle, ReadsObjAndStlAlike) {
    const MeshDef obj = read_mesh_file(kCube);
    EXPECT_EQ(obj.vertices.size(), 8u);
    EXPECT_EQ(obj.triangles.size(), 12u);
    // The same cube as ASCII STL: corners repeated per facet, merged into 8 vertices again.
    const std::string dir = temp_dir("stl");
    std::string stl = "solid cube\n";
    for (const auto& t : obj.triangles) {
        stl += " facet normal 0 0 0\n  outer loop\n";
        for (uint32_t v : t) {
            char line[128];
            std::snprintf(line, sizeof line, "   vertex %g %g %g\n", obj.vertices[v][0], obj.vertices[v][1], obj.vertices[v][2]);
            stl += line;
        }
        stl += "  endloop\n endfacet\n";
    }
    write_file(dir + "/cube.stl", stl + "endsolid cube\n");
    const MeshDef from_stl = read_mesh_file(dir + "/cube.stl");
    EXPECT_EQ(from_stl.vertices.size(), 8u);
    EXPECT_EQ(from_stl.triangles.size(), 12u);
    ObstacleDef o;
    o.shape = "mesh";
    o.mesh = from_stl;
    EXPECT_EQ(surface_problem(o, 3), "");
}

TEST(MeshObstacle, ScaleRotationTranslation) {
    // Scaled by 2 along x, turned 90 degrees about z ((1, 0, 0) -> (0, 1, 0)), moved by (1, 2, 3).
    ObstacleDef o;
    o.shape = "mesh";
    o.mesh.vertices = {{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}};
    o.scale = {2.0, 1.0, 1.0};
    o.rotation = {0.0, 0.0, 90.0};
    o.translation = {1.0, 2.0, 3.0};
    const std::vector<Vec3d> x = mesh_world_vertices(o);
    const Vec3d expected[2] = {{1.0, 4.0, 3.0}, {0.0, 2.0, 3.0}};
    for (int v = 0; v < 2; ++v)
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(x[v][a], expected[v][a], 1e-12) << "vertex " << v << " axis " << a;
}

TEST(MeshObstacle, SignedDistanceOfACubeMesh) {
    const ObstacleDef o = cube_mesh({0.1, 0.2, 0.3}, {0.3, 0.3, 0.5});
    const SurfaceObstacle<3> s = make_surface_obstacle<3>(o);
    // Inside: the nearest face; outside past a corner: the distance to the corner.
    EXPECT_NEAR(surface_signed_distance<3>(s, Vec<3>{{0.2f, 0.22f, 0.4f}}), -0.02, 1e-6);
    EXPECT_NEAR(surface_signed_distance<3>(s, Vec<3>{{0.34f, 0.33f, 0.3f}}), 0.05, 1e-6);
    EXPECT_NEAR(surface_signed_distance<3>(s, Vec<3>{{0.2f, 0.25f, 0.55f}}), 0.05, 1e-6);
}

// The cube as a mesh against the analytic box of the same extent, 0.3a high on the floor of the 3D dam break:
// boundary particles within 3% (both sample a shell two support radii thick, one by a lattice fitted to the
// box, the other by the faces' lattices; on a box whose faces lie in the fluid's lattice planes, as here,
// both give the same points), and the surge front within one spacing of the analytic box's from t = 0.1 s
// until it has run over the box, at 0.25 s. Later the two runs drift apart as any two runs whose sums add
// the same terms in another order: measured 0.4 spacings at 0.25 s, 2 spacings in the splash at 0.3 s.
TEST(MeshObstacle, BoxAsMeshBehavesAsTheAnalyticBox) {
    const double a = 0.146, dx = a / 10;
    const Vec3d lo{2.0 * a, 0.0, 0.0}, hi{2.5 * a, 0.3 * a, a};
    SimulationDef bare = dam_break_onto(box(lo, hi));
    bare.obstacles.clear();
    const size_t walls = Simulation(bare).boundary_count();
    ThreadPoolJobSystem pool(2);
    Simulation analytic(dam_break_onto(box(lo, hi)), &pool), mesh(dam_break_onto(cube_mesh(lo, hi)), &pool);
    const double n_analytic = static_cast<double>(analytic.boundary_count() - walls);
    const double n_mesh = static_cast<double>(mesh.boundary_count() - walls);
    std::printf("[mesh box] boundary particles: analytic box %.0f, mesh %.0f\n", n_analytic, n_mesh);
    EXPECT_NEAR(n_mesh, n_analytic, 0.03 * n_analytic);
    double front_analytic = 0.0, front_mesh = 0.0;
    for (int k = 0; k <= 6; ++k) {  // t = 0.1 to 0.25 s
        const double t = 0.1 + 0.025 * k;
        ASSERT_TRUE(analytic.advance_to(t).ok);
        ASSERT_TRUE(mesh.advance_to(t).ok);
        front_analytic = surge_front(analytic, 1.5 * dx, dx);
        front_mesh = surge_front(mesh, 1.5 * dx, dx);
        std::printf("[mesh box] front at %.3f s: analytic box %.4f m, mesh %.4f m\n", t, front_analytic, front_mesh);
        EXPECT_NEAR(front_mesh, front_analytic, dx) << "t = " << t << " s";
    }
    EXPECT_GT(front_analytic, hi[0] + 3 * dx);  // the surge has run over the box, so the box shaped it
}

// A violent run onto a sloped mesh wall: the shipped wedge (meshes/wedge.obj, a 0.4 slope) turned 15
// degrees about y, in the path of the 3D dam break to t = 0.6 s (the surge hits it at ~1.5 m/s and runs up
// and over it). The wedge is convex, so a point is inside it when it is behind every face
// plane; the deepest fluid particle behind all planes must stay short of the first layer of boundary
// particles, half a spacing deep, the leak criterion of the domain walls (expect_no_leak).
TEST(MeshObstacle, NoParticlePassesASlopedMeshWall) {
    const double a = 0.146, dx = a / 10;
    ObstacleDef wedge;
    wedge.shape = "mesh";
    wedge.file = scenes_dir() + "/meshes/wedge.obj";
    wedge.mesh = read_mesh_file(wedge.file);
    wedge.scale = {0.2, 0.2, 0.06};
    wedge.rotation = {0.0, 15.0, 0.0};
    wedge.translation = {0.3, 0.0, 0.1};
    SimulationDef def = dam_break_onto(wedge);
    ASSERT_TRUE(validate_def(def).empty()) << validate_def(def).front();
    // The wedge's face planes (outward normal n, offset c: n.x > c outside), from its world triangles.
    const SurfaceObstacle<3> s = make_surface_obstacle<3>(wedge);
    std::vector<std::array<double, 4>> planes;
    for (size_t f = 0; f < s.normals.size(); ++f) {
        const Vec<3>& n = s.normals[f];
        planes.push_back({n[0], n[1], n[2], dot(n, s.corners[3 * f])});
    }
    ThreadPoolJobSystem pool(2);
    Simulation sim(def, &pool);
    double deepest = 0.0, worst_density = 0.0;
    size_t leaked = 0;
    const std::string err = run_until(sim, 0.6, 5, [&](const Simulation& r) {
        const float* x = r.positions();
        for (size_t i = 0; i < r.fluid_count(); ++i) {
            double outside = -1e30;  // signed distance to the convex wedge from inside: the largest plane distance
            for (const auto& p : planes)
                outside = std::max(outside, p[0] * x[3 * i] + p[1] * x[3 * i + 1] + p[2] * x[3 * i + 2] - p[3]);
            deepest = std::max(deepest, -outside);
        }
        leaked = std::max(leaked, count_leaked_through_walls(r));
        worst_density = std::max(worst_density, r.stats().density_error_max);
    });
    ASSERT_EQ(err, "");
    std::printf("[mesh wedge] deepest fluid particle %.2f spacings inside the wedge; largest compression %.2f%%\n",
                deepest / dx, 100.0 * worst_density);
    EXPECT_LT(deepest, 0.5 * dx) << "a fluid particle reached the wedge's boundary particles";
    EXPECT_EQ(leaked, 0u);
    EXPECT_LT(worst_density, 0.1);  // the obstacle case's explosion bound (tests/test_solver_cases.h)
}

// A tank whose floor and four walls are meshes (the unit cube scaled to slabs two spacings thick, inside a
// larger domain), filled with a block of water: the boundary volumes of the mesh walls, completed by the
// rest-lattice fluid, hold the block at rest density wherever its kernel support is full, as the domain
// walls do (Simulation.RestStateHasRestDensity: density error below 1e-4, float round-off of the sums);
// the faces lie in the fluid's lattice planes, so the mesh's samples continue the fluid's lattice as the
// domain walls' do. Then DFSPH holds it for 0.5 s within the hydrostatic tank case's tolerance
// (solver.max_density_error 0.1% on average, tests/test_solver_cases.h) with no particle entering a wall.
TEST(MeshObstacle, MeshWallsHoldATankAtRestDensity) {
    const double dx = 0.01;
    SimulationDef def;
    def.dimension = 3;
    def.particle_spacing = dx;
    def.domain.min = {0.0, 0.0, 0.0};
    def.domain.max = {0.16, 0.16, 0.16};
    const double t = 2 * dx, in0 = 0.02 + t, in1 = 0.14 - t;  // walls from 0.02 to 0.14, two spacings thick
    def.obstacles = {cube_mesh({0.02, 0.02, 0.02}, {0.14, 0.02 + t, 0.14}),  // floor
                     cube_mesh({0.02, in0, 0.02}, {0.02 + t, 0.14, 0.14}), cube_mesh({in1, in0, 0.02}, {0.14, 0.14, 0.14}),
                     cube_mesh({in0, in0, 0.02}, {in1, 0.14, 0.02 + t}), cube_mesh({in0, in0, in1}, {in1, 0.14, 0.14})};
    FluidBlockDef water;
    water.min = {in0, in0, in0};
    water.max = {in1, in0 + 0.06, in1};
    def.fluid_blocks = {water};
    def.fluid.density_diffusion = 0.0;
    ASSERT_TRUE(validate_def(def).empty()) << validate_def(def).front();
    ThreadPoolJobSystem pool(2);
    Simulation sim(def, &pool);
    EXPECT_EQ(sim.fluid_count(), 8u * 6u * 8u);
    const Stats s0 = sim.stats();
    std::printf("[mesh tank] initial density error max %.2e\n", s0.density_error_max);
    EXPECT_LT(s0.density_error_max, 1e-4);
    double err_sum = 0.0, deepest_y = 1.0;
    int samples = 0;
    const std::string err = run_until(sim, 0.5, 1, [&](const Simulation& r) {
        err_sum += r.stats().density_error_avg;
        ++samples;
        const float* x = r.positions();
        for (size_t i = 0; i < r.fluid_count(); ++i) deepest_y = std::min(deepest_y, static_cast<double>(x[3 * i + 1]));
    });
    ASSERT_EQ(err, "");
    std::printf("[mesh tank] mean density error %.3f%%, lowest particle %.2f spacings above the floor face\n",
                100.0 * err_sum / samples, (deepest_y - in0) / dx);
    EXPECT_LE(err_sum / samples, def.solver.max_density_error);
    EXPECT_GT(deepest_y, in0);  // the mesh floor's face: no particle centre reaches the floor's particles
}

// Bad meshes and polygons: the message names the scene file, the obstacle, the mesh file and what is wrong.
TEST(MeshObstacle, BadMeshesAreRefusedWithTheReason) {
    const std::string dir = temp_dir("bad");
    Json scene = base_scene_3d();
    auto error_with = [&](const std::string& obj_text) {
        write_file(dir + "/m.obj", obj_text);
        return load_error(scene, dir);
    };
    EXPECT_EQ(error_with(cube_text()), "");
    const std::string prefix = dir + "/scene.json: obstacles.0";

    fs::remove(dir + "/m.obj");
    std::string m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, prefix + ".file: mesh file \"m.obj\" (" + dir + "/m.obj): no such file")) << m;

    fs::create_directories(dir + "/d.obj");
    scene["obstacles"][0]["file"] = "d.obj";
    m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, "mesh file \"d.obj\"") && contains(m, "is a directory")) << m;
    scene["obstacles"][0]["file"] = "m.ply";
    write_file(dir + "/m.ply", "ply\n");
    m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, "expected an OBJ or STL file (.obj, .stl), got \".ply\"")) << m;
    scene["obstacles"][0]["file"] = "m.obj";

    m = error_with("this is not a mesh\n");
    EXPECT_TRUE(contains(m, prefix + ".file: mesh file \"m.obj\"")) << m;
    m = error_with("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 5 5 5\nf 1 2 3\nl 4 5\n");
    EXPECT_TRUE(contains(m, "lines or points; a mesh obstacle takes triangles only")) << m;

    // Open: one face of the cube missing.
    m = error_with(cube_text({{0, "# removed"}}));
    EXPECT_TRUE(contains(m, prefix + " (" + dir + "/m.obj): the mesh is not closed: 3 open edges")) << m;
    // Degenerate: a zero-area triangle (three corners on one line) added.
    m = error_with(cube_text() + "v 0.5 0 0\nf 1 9 2\n");
    EXPECT_TRUE(contains(m, "1 of the 13 triangles are degenerate (zero area); the first is triangle 12 with corners "
                            "[0.2, 0, 0.2], [0.25, 0, 0.2], [0.3, 0, 0.2]")) << m;
    // A triangle turned the other way.
    m = error_with(cube_text({{1, "f 1 2 3"}}));
    EXPECT_TRUE(contains(m, "face opposite ways across their shared edge")) << m;
    // An edge on three triangles: a flap added on one of the cube's edges.
    m = error_with(cube_text() + "v -1 -1 0.5\nf 1 2 9\n");
    EXPECT_TRUE(contains(m, "is shared by 3 triangles; a closed surface has two on each edge")) << m;

    // Outside the domain.
    write_file(dir + "/m.obj", cube_text());
    scene["obstacles"][0]["translation"] = {0.35, 0, 0.2};
    m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, prefix + " (" + dir + "/m.obj): the mesh (bounds [0.35, 0, 0.2] to [0.45, 0.1, 0.3]) "
                                      "is not inside the domain [0, 0, 0] to [0.4, 0.4, 0.4]")) << m;
    scene["obstacles"][0]["translation"] = {0.2, 0, 0.2};
    scene["obstacles"][0]["scale"] = {0, 1, 1};
    m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, "obstacles.0.scale: expected a list of 3 numbers")) << m;
    scene["obstacles"][0]["scale"] = {0.1, 0.1, 0.1};

    // Keys: a mesh needs a file and takes no points; a polygon is 2D.
    scene["obstacles"][0].erase("file");
    m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, "obstacles.0: a mesh needs \"file\"")) << m;
    scene["obstacles"][0]["file"] = "m.obj";
    scene["obstacles"][0]["points"] = Json::parse("[[0, 0], [1, 0], [0, 1]]");
    m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, "obstacles.0.points: a mesh takes file, scale, rotation and translation, not points")) << m;
    scene["obstacles"] = Json::parse(R"([{"shape": "polygon", "points": [[0, 0], [1, 0], [0, 1]]}])");
    m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, "obstacles.0.shape: a polygon is a 2D obstacle (this scene has dimension = 3)")) << m;
}

TEST(MeshObstacle, MeshIn2DIsRefused) {
    const std::string dir = temp_dir("mesh2d");
    Json scene = Json::parse(R"({
      "version": 1, "dimension": 2, "particle_spacing": 0.02,
      "domain": {"min": [0, 0], "max": [1, 1]},
      "obstacles": [{"shape": "mesh", "file": "m.obj"}]
    })");
    const std::string m = load_error(scene, dir);
    EXPECT_TRUE(contains(m, "scene.json: obstacles.0.shape: a mesh is a 3D obstacle (this scene has dimension = 2); "
                            "in 2D give it as a polygon")) << m;
}

TEST(PolygonObstacle, BadPolygonsAreRefusedWithTheReason) {
    auto error_of = [](const std::string& points) {
        Json scene = Json::parse(R"({
          "version": 1, "dimension": 2, "particle_spacing": 0.02,
          "domain": {"min": [0, 0], "max": [1, 1]},
          "fluid_blocks": [{"min": [0, 0], "max": [0.2, 0.4]}]
        })");
        scene["obstacles"] = Json::array({Json{{"shape", "polygon"}, {"points", Json::parse(points)}}});
        try {
            parse_scene(scene.dump(), "poly.json");
        } catch (const SceneError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_EQ(error_of("[[0.5, 0], [0.7, 0], [0.7, 0.1]]"), "");
    EXPECT_EQ(error_of("[[0.5, 0], [0.7, 0.1], [0.7, 0]]"), "");  // clockwise is as good
    std::string m = error_of("[[0.5, 0], [0.7, 0]]");
    EXPECT_TRUE(contains(m, "poly.json: obstacles.0: a polygon needs at least 3 points, got 2")) << m;
    m = error_of("[[0.5, 0], [0.7, 0, 1], [0.7, 0.1]]");
    EXPECT_TRUE(contains(m, "poly.json: obstacles.0.points: expected a list of [x, y] points, got")) << m;
    m = error_of("[[0.5, 0], [0.7, 0], [0.7, 0], [0.7, 0.1]]");
    EXPECT_TRUE(contains(m, "points 1 and 2 are the same point [0.7, 0] (a zero-length edge)")) << m;
    m = error_of("[[0.5, 0], [0.6, 0], [0.7, 0]]");
    EXPECT_TRUE(contains(m, "the points enclose no area (they lie on one line)")) << m;
    m = error_of("[[0.5, 0], [0.7, 0.1], [0.7, 0], [0.5, 0.1]]");  // a bow tie
    EXPECT_TRUE(contains(m, "edges 0 ([0.5, 0] to [0.7, 0.1]) and 2 ([0.7, 0] to [0.5, 0.1]) cross: the polygon "
                            "intersects itself")) << m;
    m = error_of("[[0.5, 0], [0.9, 0], [0.9, 0.1], [0.7, 0], [0.6, 0.1]]");  // a corner touching an edge
    EXPECT_TRUE(contains(m, "the polygon intersects itself")) << m;
    m = error_of("[[0.9, 0], [1.2, 0], [1.2, 0.1]]");
    EXPECT_TRUE(contains(m, "obstacles.0: the polygon (bounds [0.9, 0] to [1.2, 0.1]) is not inside the domain")) << m;
}

// A polygon obstacle equal to a box samples as the analytic box does: the same boundary particles (its edges
// lie in the fluid's lattice lines, so the edges' lattices are the box lattice's outer rows), give or take
// the corners, and the fluid is carved the same way.
TEST(PolygonObstacle, RectangleSamplesAsTheAnalyticBox) {
    SimulationDef def = dam_break_2d(0.146, 25, 0.4);
    const double dx = def.particle_spacing;
    const Vec3d lo{50 * dx, 0.0, 0.0}, hi{60 * dx, 8 * dx, 0.0};
    SimulationDef with_box = def, with_polygon = def;
    with_box.obstacles = {box(lo, hi)};
    ObstacleDef polygon;
    polygon.shape = "polygon";
    polygon.points = {{lo[0], lo[1]}, {hi[0], lo[1]}, {hi[0], hi[1]}, {lo[0], hi[1]}};
    with_polygon.obstacles = {polygon};
    const Simulation a(with_box), b(with_polygon);
    EXPECT_EQ(a.fluid_count(), b.fluid_count());
    const double n = static_cast<double>(a.boundary_count());
    EXPECT_NEAR(static_cast<double>(b.boundary_count()), n, 0.01 * n);
}

TEST(PolygonObstacle, ShippedScenesLoad) {
    for (const char* name : {"ramp_2d", "ramp_3d"}) {
        SimulationDef def;
        ASSERT_NO_THROW(def = load_scene(find_scene(name))) << name;
        EXPECT_TRUE(validate_def(def).empty()) << name;
        const Simulation sim(def);
        EXPECT_GT(sim.boundary_count(), 0u);
    }
}
