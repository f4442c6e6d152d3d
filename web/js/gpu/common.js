// What every WGSL pass of the WebGPU backend shares: the parameter block (one uniform buffer), the SPH
// kernel (kernels/kernel.h: same pieces and normalisation, sigma from the core), the uniform grid's cell
// lookup and the neighbour loop over the 3^D cells around a point.
//
//     const code = prelude(dim) + `@compute @workgroup_size(64) fn main(...) { ${neighbourLoop('xi', '0u', 'body')} }`;

/// Threads per workgroup of the per-particle passes.
export const WG = 64;
/// Threads per workgroup of the scans and reductions.
export const WG_REDUCE = 256;
/// Steps one batch (one submit) may take: the length of the per-step dt log.
export const MAX_BATCH = 1024;

/// Float slots of the parameter block (16 rows of 4; u32 rows are written through a Uint32Array view).
export const P = {
  gridMin: 0, gridDims: 4, gravity: 8, lower: 12, upper: 16, pointer: 20, pointerVel: 24, counts: 28, eos: 32,
  visc: 36, step: 40, misc: 44, density: 48, pbf: 52, dfsph: 56, dfsphInt: 60, size: 64,
};

/// The codes of fluid.viscosity.model in the parameter block (P.misc.w).
export const VISCOSITY = { artificial: 0, laminar: 1, none: 2 };

/// The WGSL prelude for dimension `dim`: the Params struct at group 0 binding 0, the kernel and the grid.
export function prelude(dim) {
  return /* wgsl */ `
const DIM: u32 = ${dim}u;
struct Params {
  gridMin: vec4<f32>,    // grid origin (m); w: 1 / cell size
  gridDims: vec4<u32>,   // cells per axis; w: cell count C
  gravity: vec4<f32>,    // m/s^2; w: particle mass m
  lower: vec4<f32>,      // escape box (domain - slack); w: support radius H
  upper: vec4<f32>,      // escape box (domain + slack); w: smoothing length h
  pointer: vec4<f32>,    // pointer centre (m); w: radius (0: off)
  pointerVel: vec4<f32>, // pointer velocity (m/s); w: push strength (m/s^2)
  counts: vec4<u32>,     // fluid count, boundary count, kernel (0 cubic spline, 1 Wendland C2), EoS (0 Tait, 1 linear)
  eos: vec4<f32>,        // rho0, c0, gamma, clamp negative pressure (1 or 0)
  visc: vec4<f32>,       // alpha, boundary alpha, kernel sigma, pointer follow rate (1/s)
  step: vec4<f32>,       // cfl, dt_min, dt_max, blow-up density error
  misc: vec4<u32>,       // displayed field, solver.min_iterations, solver.max_iterations, viscosity model (VISCOSITY)
  density: vec4<f32>,    // delta-SPH coefficient delta (0: summation density), DFSPH's or PBF's Jacobi relaxation
                         // (stableRelaxation), laminar kinematic viscosity nu (m^2/s), surface tension gamma
  pbf: vec4<f32>,        // PBF: solver.max_density_error, eps (m^D), eps_v (m/s); the XSPH coefficient (every solver)
  dfsph: vec4<f32>,      // DFSPH: solver.max_density_error, solver.max_divergence_error, chebyshev rho^2, alpha's guard
  dfsphInt: vec4<u32>,   // DFSPH: free-surface neighbour count, solver.adaptive_dt (1 or 0), 0, 0
}
@group(0) @binding(0) var<uniform> P: Params;

// W(r) (1/m^D), Monaghan's cubic spline or Wendland C2 with support H (kernels/kernel.h).
fn kernelW(r: f32) -> f32 {
  let s = r / P.lower.w;
  if (s >= 1.0) { return 0.0; }
  let sigma = P.visc.z;
  if (P.counts.z == 0u) {
    let q = 2.0 * s;
    if (q < 1.0) { return sigma * (1.0 - 1.5 * q * q + 0.75 * q * q * q); }
    let t = 2.0 - q;
    return sigma * 0.25 * t * t * t;
  }
  let t = 1.0 - s;
  let t2 = t * t;
  return sigma * t2 * t2 * (1.0 + 4.0 * s);
}

// F = W'(r) / r (1/m^(D+2)) for r > 0, so grad_i W = (x_i - x_j) F.
fn kernelF(r: f32) -> f32 {
  let H = P.lower.w;
  let s = r / H;
  if (s >= 1.0) { return 0.0; }
  let sigma = P.visc.z;
  if (P.counts.z == 0u) {
    let q = 2.0 * s;
    let dq = 2.0 / H;
    if (q < 1.0) { return sigma * dq * dq * (-3.0 + 2.25 * q); }
    let t = 2.0 - q;
    return -sigma * dq * 0.75 * t * t / r;
  }
  let t = 1.0 - s;
  return -sigma * 20.0 * t * t * t / (H * H);
}

// Pressure (Pa) at density rho: Tait or linear, with the optional clamp of negative pressures (eos/equation_of_state.h).
fn eosPressure(rho: f32) -> f32 {
  let rho0 = P.eos.x;
  let c2 = P.eos.y * P.eos.y;
  var p: f32;
  if (P.counts.w == 0u) {
    let gamma = P.eos.z;
    let ratio = rho / rho0;
    var power: f32;
    if (gamma == 7.0) {
      let r2 = ratio * ratio;
      power = r2 * r2 * r2 * ratio;
    } else {
      power = pow(max(ratio, 0.0), gamma);
    }
    p = rho0 * c2 / gamma * (power - 1.0);
  } else {
    p = c2 * (rho - rho0);
  }
  if (P.eos.w > 0.5 && p < 0.0) { return 0.0; }
  return p;
}

// The fluid viscosity's acceleration on i from neighbour j (world_forces.cpp) for x_ij = d, v_ij, r^2, F_ij and
// the two densities: Monaghan's (1992) artificial viscosity on approaching pairs (alpha = P.visc.x), or
// Morris, Fox & Zhu's (1997) laminar term m nu (rho_i + rho_j) / (rho_i rho_j) (x_ij . grad W) / (r^2 + 0.01 h^2)
// v_ij (viscosity_morris1997.h), or none.
fn fluidViscosity(d: vec3<f32>, vij: vec3<f32>, r2: f32, F: f32, rhoI: f32, rhoJ: f32) -> vec3<f32> {
  let h = P.upper.w;
  let m = P.gravity.w;
  let model = P.misc.w;
  if (model == ${VISCOSITY.none}u) { return vec3<f32>(0.0); }
  if (model == ${VISCOSITY.laminar}u) {
    return vij * (m * P.density.z * (rhoI + rhoJ) / (rhoI * rhoJ) * (r2 * F) / (r2 + 0.01 * h * h));
  }
  let vx = dot(vij, d);
  if (vx >= 0.0) { return vec3<f32>(0.0); }
  let fluidVisc = -P.visc.x * P.eos.y * h * m;
  return d * -(fluidVisc * vx * F / ((r2 + 0.01 * h * h) * (0.5 * (rhoI + rhoJ))));
}

// The walls' artificial viscosity on i from wall particle b (x_ib = d, the fluid velocity vi, r^2, F_ib, the
// wall particle's volume V_b): Monaghan's term with boundary_alpha (P.visc.y) on approaching pairs.
fn wallViscosity(d: vec3<f32>, vi: vec3<f32>, r2: f32, F: f32, volume: f32, rhoI: f32) -> vec3<f32> {
  let vx = dot(vi, d);
  if (P.visc.y <= 0.0 || vx >= 0.0) { return vec3<f32>(0.0); }
  let h = P.upper.w;
  let wallVisc = -P.visc.y * P.eos.y * h * P.eos.x;
  return d * -(wallVisc * volume * vx * F / ((r2 + 0.01 * h * h) * rhoI));
}

// What a forces pass reduces per workgroup for the step's decision: (|v|^2, |a|^2, compression, 1 for a
// non-finite acceleration).
fn stepMaxima(a: vec3<f32>, vi: vec3<f32>, rhoI: f32) -> vec4<f32> {
  let a2 = dot(a, a);
  if (!finite(a2)) { return vec4<f32>(dot(vi, vi), 0.0, 0.0, 1.0); }
  return vec4<f32>(dot(vi, vi), a2, max(0.0, rhoI / P.eos.x - 1.0), 0.0);
}

fn cellCoord(x: vec3<f32>) -> vec3<i32> {
  let c = vec3<i32>(floor((x - P.gridMin.xyz) * P.gridMin.w));
  return clamp(c, vec3<i32>(0), vec3<i32>(P.gridDims.xyz) - vec3<i32>(1));
}
fn cellIndex(c: vec3<i32>) -> u32 {
  return u32(c.x) + P.gridDims.x * (u32(c.y) + P.gridDims.y * u32(c.z));
}
// Whether x lies in the escape box (the domain with its wall layers); lo <= x <= hi fails for NaN and Inf.
fn insideEscapeBox(x: vec3<f32>) -> bool {
  return all(x >= P.lower.xyz) && all(x <= P.upper.xyz);
}
fn finite(x: f32) -> bool {
  return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}
`;
}

/// WGSL that runs `body` for every index j (a u32 variable) in the cells around `xi` (a vec3<f32>
/// expression): the 3^D cells, each row of three cells along x one contiguous range of `cellStart`
/// entries from `base` (0u: fluid, C + 1: boundary).
export function neighbourLoop(xi, base, body) {
  return /* wgsl */ `{
    let nc = cellCoord(${xi});
    let zr = select(0, 1, DIM == 3u);
    for (var dz = -zr; dz <= zr; dz++) {
      let z = nc.z + dz;
      if (z < 0 || z >= i32(P.gridDims.z)) { continue; }
      for (var dy = -1; dy <= 1; dy++) {
        let y = nc.y + dy;
        if (y < 0 || y >= i32(P.gridDims.y)) { continue; }
        let row = P.gridDims.x * (u32(y) + P.gridDims.y * u32(z)) + ${base};
        let jb = cellStart[row + u32(max(nc.x - 1, 0))];
        let je = cellStart[row + u32(min(nc.x + 1, i32(P.gridDims.x) - 1)) + 1u];
        for (var j = jb; j < je; j++) { ${body} }
      }
    }
  }`;
}

/// WGSL: an entry point `main` that writes the sum of `perParticle(i)` (a vec2<f32> function) over each
/// workgroup's particles to partials[workgroup].xy (needs a `partials` array): an iterative solve's evaluate pass.
export const sumPerWorkgroup = (perParticle) => /* wgsl */ `
var<workgroup> tmp: array<vec2<f32>, ${WG}>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>,
    @builtin(local_invocation_index) l: u32, @builtin(workgroup_id) wg: vec3<u32>) {
  tmp[l] = ${perParticle}(g.x);
  workgroupBarrier();
  for (var s = ${WG / 2}u; s > 0u; s = s / 2u) {
    if (l < s) { tmp[l] = tmp[l] + tmp[l + s]; }
    workgroupBarrier();
  }
  if (l == 0u) { partials[wg.x] = vec4<f32>(tmp[0], 0.0, 0.0); }
}`;

/// WGSL: the start of an iterative solve's check pass, an entry point `main` of WG_REDUCE threads: the sums
/// of the `groups` partials (compression, residual) reduced, then on thread 0 of a solve still going (needs
/// `solve` with iter, done, residual, error) the iteration counted (unless `first`), `it`, and the means
/// `residual` and solve.error over the particles; `body` follows (WGSL statements).
export const solveCheck = (groups, first, body) => /* wgsl */ `
var<workgroup> tmp: array<vec2<f32>, ${WG_REDUCE}>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(local_invocation_index) l: u32) {
  var v = vec2<f32>(0.0);
  for (var k = l; k < ${groups}u; k = k + ${WG_REDUCE}u) { v = v + partials[k].xy; }
  tmp[l] = v;
  workgroupBarrier();
  for (var s = ${WG_REDUCE / 2}u; s > 0u; s = s / 2u) {
    if (l < s) { tmp[l] = tmp[l] + tmp[l + s]; }
    workgroupBarrier();
  }
  if (l != 0u || solve.done != 0u) { return; }
  ${first ? '' : 'solve.iter = solve.iter + 1u;'}
  let it = solve.iter;
  let count = f32(max(P.counts.x, 1u));
  let residual = tmp[0].y / count;
  solve.residual = residual;
  solve.error = tmp[0].x / count;
  ${body}
}`;

/// Rest-lattice neighbour count (self excluded) within the support and sum_j |m grad W_ij|^2 over it, as the
/// core's for_each_rest_lattice_neighbor gives them (pressure_solver.h), its distances in float32 as there:
/// at support ratio 2 the sites two spacings away lie on the support's edge, and whether they count depends
/// on the rounding of H and r.
export function restLattice(setup) {
  const f = Math.fround, dim = setup.dimension, dx = f(setup.spacing), H = f(setup.supportRadius), m = setup.mass;
  const sigma = setup.kernelSigma, wendland = setup.kernel === 'wendland_c2';
  const F = (r) => {
    const s = r / H;
    if (s >= 1) return 0;
    if (!wendland) {
      const q = 2 * s, dq = 2 / H;
      if (q < 1) return sigma * dq * dq * (-3 + 2.25 * q);
      return -sigma * dq * 0.75 * (2 - q) * (2 - q) / r;
    }
    return -sigma * 20 * (1 - s) ** 3 / (H * H);
  };
  const reach = Math.ceil(H / dx);
  let count = 0, squares = 0;
  for (let k = dim === 3 ? -reach : 0; k <= (dim === 3 ? reach : 0); ++k) {
    for (let j = -reach; j <= reach; ++j) {
      for (let i = -reach; i <= reach; ++i) {
        const x = f(i * dx), y = f(j * dx), z = f(k * dx);
        const r = f(Math.sqrt(f(f(f(x * x) + f(y * y)) + f(z * z))));
        if (r > 0 && r < H) {
          count += 1;
          squares += (r * F(r) * m) ** 2;
        }
      }
    }
  }
  return { count, squares };
}

/// A compute pipeline from `code` and `entry`, with its own (auto) bind group layout.
export function pipeline(device, code, entry, label) {
  const module = device.createShaderModule({ code, label });
  return device.createComputePipeline({ layout: 'auto', compute: { module, entryPoint: entry }, label: `${label}.${entry}` });
}

/// A bind group for `pipe` from buffers in binding order (binding 0 is always the parameter block).
export function bindGroup(device, pipe, buffers) {
  return device.createBindGroup({
    layout: pipe.getBindGroupLayout(0),
    entries: buffers.map((buffer, binding) => ({ binding, resource: { buffer } })),
  });
}

/// Records the {pipe, group} `p` as a compute pass of its own whose workgroup count the GPU wrote into `args`
/// (an iterative solve's passes: 0 workgroups once its check has stopped it).
export function encodeIndirect(encoder, p, args) {
  const pass = encoder.beginComputePass();
  pass.setPipeline(p.pipe);
  pass.setBindGroup(0, p.group);
  pass.dispatchWorkgroupsIndirect(args, 0);
  pass.end();
}

/// The iterations an iterative solve encodes per step in the next batch, from `k` encoded in the last one and
/// its readback (the `most` used in a step, the `short` steps that needed more, the `steps` taken): twice as
/// many after a shortfall, else towards twice the most used plus 2 by at most a quarter per batch, within
/// [lo, hi]. No step waits for a readback.
export function adaptIterations(k, { most, short, steps }, lo, hi) {
  if (short > 0) return Math.min(hi, 2 * k);
  if (steps > 0) return Math.max(lo, Math.min(k, Math.max(2 * most + 2, Math.ceil(0.75 * k))));
  return k;
}

/// Records each {pipe, group, [key]: workgroups} of `list` as a compute pass of its own: Dawn on SwiftShader
/// takes about 1 ms per dispatch after the first within a pass and 0.1 ms per pass (docs/web.md, WebGPU).
export function encodeDispatches(encoder, list, key) {
  for (const p of list) {
    const pass = encoder.beginComputePass();
    pass.setPipeline(p.pipe);
    pass.setBindGroup(0, p.group);
    pass.dispatchWorkgroups(p[key]);
    pass.end();
  }
}

/// A solver's Jacobi relaxation `omega`, lowered where the kernel's support needs it, as the core's
/// JacobiRelaxation (solvers/jacobi_bound.h): min(omega, limit / lambda_max) in float32.
export function stableRelaxation(omega, setup) {
  const bound = setup.solver.jacobiBound;
  return bound > 0 ? Math.min(Math.fround(omega), Math.fround(setup.solver.jacobiProductLimit / bound)) : Math.fround(omega);
}
