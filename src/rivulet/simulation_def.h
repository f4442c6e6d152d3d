// Plain definitions of a simulation, with defaults (in the style of b2DefaultWorldDef()).
// Every field is SI. The same fields are declared once, with unit, range and documentation, in
// params.h; the scene loader, the CLI's --set and the web UI all go through that declaration.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace rivulet {

/// A 3-component vector used by definitions; in 2D the third component is ignored.
using Vec3d = std::array<double, 3>;

/// Axis-aligned box [min, max] (m).
struct BoxDef {
    Vec3d min{0.0, 0.0, 0.0};  ///< Lower corner (m).
    Vec3d max{1.0, 1.0, 1.0};  ///< Upper corner (m).
};

/// A block of fluid filled on a regular lattice.
struct FluidBlockDef {
    Vec3d min{0.0, 0.0, 0.0};       ///< Lower corner (m).
    Vec3d max{0.1, 0.1, 0.1};       ///< Upper corner (m).
    Vec3d velocity{0.0, 0.0, 0.0};  ///< Initial velocity (m/s).
    /// Lattice spacing as a multiple of the scene's particle spacing; < 1 packs the block denser than rest
    /// density (the original demo's compressed region).
    double spacing_scale = 1.0;
};

/// A closed triangle mesh in its file's coordinates (m once scaled).
struct MeshDef {
    std::vector<Vec3d> vertices;                      ///< Vertex positions.
    std::vector<std::array<uint32_t, 3>> triangles;   ///< Vertex indices; counter-clockwise seen from outside.
};

/// A static solid obstacle, sampled with boundary particles.
struct ObstacleDef {
    std::string shape = "box";       ///< "box", "sphere" (a circle in 2D), "mesh" (3D) or "polygon" (2D).
    Vec3d min{0.0, 0.0, 0.0};        ///< Box: lower corner (m).
    Vec3d max{0.0, 0.0, 0.0};        ///< Box: upper corner (m).
    Vec3d center{0.0, 0.0, 0.0};     ///< Sphere: centre (m).
    double radius = 0.0;             ///< Sphere: radius (m).
    std::string file;                ///< Mesh: the OBJ or STL file it was read from (the scene loader reads it).
    Vec3d scale{1.0, 1.0, 1.0};      ///< Mesh: scale factors along the file's axes (1).
    Vec3d rotation{0.0, 0.0, 0.0};   ///< Mesh: rotation about x, then y, then z, after scaling (degrees).
    Vec3d translation{0.0, 0.0, 0.0};///< Mesh: translation, after rotating (m).
    MeshDef mesh;                    ///< Mesh: the triangles, before scale, rotation and translation.
    std::vector<std::array<double, 2>> points;  ///< Polygon: the corners in order, either orientation (m).
};

/// A measuring point sampled at every output interval into probes.csv (the core's Simulation::probe_values()).
struct ProbeDef {
    std::string name;                ///< Column name in probes.csv; unique within the scene.
    std::string kind = "pressure";   ///< "pressure" (Pa at a point) or "height" (free-surface elevation, m).
    /// Pressure probe: the point [x, y(, z)] (m). Height probe: the horizontal position, [x] in 2D or [x, z]
    /// in 3D, in the first components (m).
    Vec3d position{0.0, 0.0, 0.0};
};

/// Kernel choice.
struct KernelDef {
    std::string name = "cubic_spline";  ///< "cubic_spline" (Monaghan 1992) or "wendland_c2".
    double support_ratio = 2.0;         ///< Support radius H divided by the particle spacing.
};

/// Equation of state (weakly compressible solver).
struct EosDef {
    std::string name = "tait";      ///< "tait": p = B((rho/rho0)^gamma - 1); "linear": p = c0^2 (rho - rho0).
    double speed_of_sound = 30.0;   ///< c0 (m/s); rule of thumb c0 >= 10 v_max gives ~1% density error.
    double gamma = 7.0;             ///< Tait exponent.
    bool clamp_negative_pressure = true;  ///< Clamp p < 0 to 0 (avoids tensile instability at free surfaces).
};

/// Viscosity choice.
struct ViscosityDef {
    std::string model = "artificial";  ///< "artificial" (Monaghan 1992), "laminar" (Morris et al. 1997), "none".
    double alpha = 0.02;               ///< Artificial viscosity coefficient (dimensionless).
    double kinematic = 1.0e-6;         ///< Laminar kinematic viscosity nu (m^2/s); water is 1e-6.
    double boundary_alpha = 0.0;       ///< Artificial viscosity against walls (0 = free slip).
    double xsph = 0.0;                 ///< XSPH velocity smoothing epsilon (Monaghan 1989), 0 = off.
};

/// Fluid material.
struct FluidDef {
    double rest_density = 1000.0;  ///< rho0 (kg/m^3).
    KernelDef kernel;              ///< Smoothing kernel.
    EosDef eos;                    ///< Equation of state.
    ViscosityDef viscosity;        ///< Viscosity model.
    double surface_tension = 0.0;  ///< Surface tension coefficient (Akinci et al. 2013), 0 = off.
    /// delta of the delta-SPH density diffusion (dimensionless; Molteni & Colagrossi 2009, hydrostatic form of
    /// Fourtakas et al. 2019), WCSPH only: > 0 evolves density by the continuity equation with the diffusion
    /// term, 0 = density by kernel summation (the default: docs/solvers.md, WCSPH).
    double density_diffusion = 0.0;
};

/// Settings of position based fluids (solver.name = "pbf").
struct PbfDef {
    double vorticity_confinement = 0.03;  ///< Vorticity confinement strength eps_v (m/s) of Macklin & Mueller (2013), 0 = off.
};

/// Pressure solver and time stepping.
struct SolverDef {
    std::string name = "dfsph";         ///< Registered solver name (see solver_names()); the default is docs/solvers.md's pick.
    double cfl = 0.4;                   ///< CFL number: dt <= cfl * h / (c0 + v_max) (WCSPH) or cfl * h / v_max.
    double dt_min = 1.0e-7;             ///< A step that would be shorter is an explosion (s).
    double dt_max = 2.0e-3;             ///< Longest step allowed (s).
    double max_density_error = 0.001;   ///< Iterative solvers: target average density error (fraction).
    double max_divergence_error = 1.0e-3; ///< DFSPH divergence solver target: mean |Drho/Dt| dt / rho0 per step (0.1%, as SPlisHSPlasH's maxErrorV).
    int min_iterations = 2;             ///< Iterative solvers: minimum iterations per step.
    int max_iterations = 100;           ///< Iterative solvers: maximum iterations per step.
    double blowup_density_error = 0.3;  ///< A density error above this (fraction) stops the run as exploded.
    bool cache_gradients = true;        ///< Iterative solvers: keep each listed pair's kernel gradient (12 B per fluid pair) instead of recomputing it per visit.
    double chebyshev_rho = 0.95;        ///< DFSPH and IISPH: spectral-radius estimate of the Chebyshev acceleration of their Jacobi solves (Wang 2015), 0 = off.
    std::string pressure_gradient = "symmetric"; ///< DFSPH, PCISPH, IISPH: "symmetric" (the kernel's gradient) or "corrected" (Bonet & Lok 1999) in the pressure force.
    bool adaptive_dt = true;            ///< DFSPH, IISPH, PCISPH: halve the next steps after a solve that ends at max_iterations short of its tolerance (solvers/convergence_dt.h).
    PbfDef pbf;                         ///< Position based fluids settings.
};

/// Output requested by the scene (used by the CLI; the core ignores it).
struct OutputDef {
    double interval = 0.02;     ///< Simulated seconds between frames.
    std::string format = "vtk"; ///< "vtk", "csv" or "none".
};

/// Everything that defines a simulation. Start from the defaults and change what you need.
struct SimulationDef {
    std::string description;                ///< One-line description of the scene.
    int dimension = 2;                      ///< 2 or 3.
    double particle_spacing = 0.01;         ///< Lattice spacing of fluid and boundary particles (m).
    Vec3d gravity{0.0, -9.81, 0.0};         ///< Gravitational acceleration (m/s^2).
    BoxDef domain;                          ///< Closed box; its walls are boundary particles.
    std::vector<FluidBlockDef> fluid_blocks;///< Fluid initial condition.
    std::vector<ObstacleDef> obstacles;     ///< Static obstacles.
    std::vector<ProbeDef> probes;           ///< Pressure probes and wave gauges (measurement only).
    FluidDef fluid;                         ///< Material.
    SolverDef solver;                       ///< Pressure solver and time stepping.
    double start_time = 0.0;                ///< Simulated time of the initial state (s).
    double end_time = 1.0;                  ///< Simulated time at which a run stops (s).
    OutputDef output;                       ///< Output request.
    size_t max_particles = 5000000;         ///< Refuse scenes with more particles (fluid + boundary) than this.
};

/// Returns a SimulationDef with all defaults (same as value-initialising one).
inline SimulationDef default_simulation_def() { return SimulationDef{}; }

}  // namespace rivulet
