// The DFSPH step after the grid build, as the core's dfsph solver takes it (solvers/dfsph_bender2015.cpp:
// J. Bender & D. Koschier (2017), "Divergence-free SPH for incompressible and viscous fluids", IEEE TVCG
// 23(3), Algorithms 2 and 3, with the core's departures, each measured in docs/solvers.md, DFSPH):
//   reorder     kappa, kappa^v and the last pressure follow the particles into the new cell order
//   density     rho_i = m sum_j W_ij + rho0 sum_b V_b W_ib, the neighbour count, g_b = sum_b rho0 V_b grad W_ib,
//               alpha_i = rho_i / ((g_f + 2 g_b) . (g_f + g_b) + sum_j |m grad W_ij|^2), the walls' hydrostatic
//               push sum_b V_b max(rho0 g . (x_b - x_i), -p_i) grad W_ib with the last step's p_i, and the
//               divergence solve's warm start kappa^v_i >= 0 (in full)
//   forces      gravity, the fluid viscosity (artificial or laminar), the walls' artificial viscosity, the
//               pointer force; per workgroup the largest |v|^2,
//               |a|^2, compression, non-finite accelerations, and the fluid's extent along gravity
//   finish      dt = min(dt_max, 0.25 sqrt(h / a_max), cfl h / max(v_max, sqrt(|g| H)), the convergence
//               limit of convergence_dt.h), the blow-up tests, the dt log; the divergence solve starts
//   predict     v* = v + dt (a + the walls' hydrostatic push)
//   apply       v*_i -= dt [ sum_j m (k_i + k_j) grad W_ij + 2 k_i g_b ] for the increments k = dkappa / rho
//               (kept in kappa's w), the warm start's first
//   evaluate    the projected, relaxed Jacobi update (relaxation 0.7, an increment that reverses the last one
//               halved, Chebyshev weights of Wang 2015) of kappa^v on Drho/Dt (no source for a particle with
//               fewer than 3/4 of the rest lattice's neighbours; an expanded particle recompresses at 0.2 of
//               its deficit per step) or of kappa on the predicted density, and per workgroup the sums of the
//               compression max(s, 0) and of the complementarity residual
//   check       the mean residual against the solve's tolerance (solver.max_divergence_error rho0 / dt, or
//               solver.max_density_error rho0) between its fewest and most iterations; the next Chebyshev
//               weight (restarted when a weighted iterate's residual exceeds the solve's first); once it
//               stops, the indirect dispatch arguments of the later iterations become 0 workgroups
//   between     kappa^v without its last, unapplied increment; the density solve's warm start, half the last
//               kappa (none at a wall); the density solve starts
//   final       kappa without its last increment, p = rho (kappa + kappa^v), v = v*, x += dt v*, the escape
//               test, the convergence limit's record; undo restores the step's start when a particle left
// A step encodes a number of iterations of each solve (adapt() sets them from the batch's readback, like
// PBF's); the check makes the unneeded ones empty on the GPU, and a solve cut short by that count leaves the
// step limit alone. The page's steps never land on an output time, so the core's remainder-step rules do not
// arise.
//
//     const d = new DfsphPasses(device, dim, buffers, n, nb);
//     d.setConstants(setup, f32, u32, P);   // into the parameter block's views
//     d.reset();                            // fresh warm starts, no step limit
//     d.start(encoder, grid, pressures);    // once: the initial sort and density, kappa^v = p / rho
//     d.encode(encoder, grid);              // one step, grid build included
//     d.resetBatch();                       // before a batch's steps
//     d.adapt(counters);                    // after the batch's readback of the solve block's batch counters
import { WG, WG_REDUCE, prelude, encodeDispatches, neighbourLoop, pipeline, bindGroup, sumPerWorkgroup, solveCheck, restLattice, encodeIndirect, adaptIterations, stableRelaxation } from './common.js';
import { stateStruct, reducePartials, stepDecision, pointerForce } from './wcsph.js';
import { SOLVE_BYTES } from './pbf.js';

/// Offset of the solve block's batch counters, read back with each batch into the readback's solve slot
/// (SOLVE_BYTES, the size of PBF's block); the block's bytes.
export const DFSPH_BATCH_OFFSET = 64;
export const DFSPH_SOLVE_BYTES = DFSPH_BATCH_OFFSET + SOLVE_BYTES;

// The core's constants (dfsph_bender2015.cpp, pressure_solver.h, convergence_dt.h, chebyshev_wang2015.h).
const RELAXATION = 0.7, REVERSAL_DAMPING = 0.5, WALL_DENSITY_WARM_START = 0.0, EXPANSION_RECOVERY = 0.2;
const MAX_CORRECTION_PER_STEP = 0.01, CHEBYSHEV_DELAY = 3;
const LIMIT_SHRINK = 0.5, LIMIT_FLOOR = 1 / 16, LIMIT_GROW = 1.1, LIMIT_MAX_COMPRESSION = 0.10, NO_LIMIT = 1e30;

const solveStruct = /* wgsl */ `
struct Solve {
  iter: u32, done: u32, cheb: u32, phase: u32,               // this solve: iterations, stopped, weights handed out, 0 divergence / 1 density
  omega: f32, first: f32, residual: f32, error: f32,         // the next evaluation's weight, the first and last mean residual, mean compression
  limit: f32, lastLargest: f32, lastDt: f32, fraction: f32,  // step limit (s), the largest compression at the last step's start, last dt, dt / dt_free
  divDone: u32, divConverged: u32, divIter: u32, dt: f32,    // this step's divergence solve; the step's dt (s)
  divMost: u32, divShort: u32, divSum: u32, steps: u32,      // batch: most divergence iterations, steps cut short, their sum, steps
  denMost: u32, denShort: u32, denSum: u32, reached: f32,    // batch: the same for the density solve; the last step's mean compression
}`;

/// The DFSPH passes of one step. `b`: params, pos, vel (w: density), posSorted (scratch), acc, rhoP, count,
/// keys, cellStart, bpos (w: volume), partials, state, dtLog; the solver's own buffers are made here.
export class DfsphPasses {
  constructor(device, dim, b, n, nb) {
    this.device = device;
    this.b = b;
    this.n = n;
    const pre = prelude(dim);
    const fluidBase = '0u', wallBase = 'P.gridDims.w + 1u';
    const groups = Math.ceil(n / WG);
    const usage = GPUBufferUsage.STORAGE | GPUBufferUsage.COPY_SRC | GPUBufferUsage.COPY_DST;
    const buf = (bytes, label, u = usage) => device.createBuffer({ size: Math.max(16, Math.ceil(bytes / 16) * 16), usage: u, label });
    const own = (this.own = {
      // kappa, kappa^v (m^2/s^2), the last step's pressure (Pa), the solve's last increment over rho_i
      // (m^5/(kg s^2))
      kap: buf(n * 16, 'dfsph.kappa'),
      fac: buf(n * 16, 'dfsph.gbAlpha'),   // g_b (kg/m^(D+1)), alpha
      hyd: buf(n * 16, 'dfsph.wallPush'),  // the walls' hydrostatic push sum_b V_b dp_b grad W_ib; w: neighbour count
      vs: buf(n * 16, 'dfsph.vStar'),      // v* (m/s); w: neighbour count
      vOld: buf(n * 16, 'dfsph.vOld'),
      ext: buf(groups * 16, 'dfsph.extent'), solve: buf(DFSPH_SOLVE_BYTES, 'dfsph.solve'),
      args: buf(16, 'dfsph.args', usage | GPUBufferUsage.INDIRECT),
    });
    device.queue.writeBuffer(own.args, 0, new Uint32Array([0, 1, 1, 0]));


    const density = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> cellStart: array<u32>;
@group(0) @binding(3) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> rhoP: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> count: array<f32>;
@group(0) @binding(6) var<storage, read_write> kap: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> fac: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> hyd: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let H2 = P.lower.w * P.lower.w;
  let m = P.gravity.w;
  let rho0 = P.eos.x;
  let xi = pos[i].xyz;
  var k = kap[i];
  let pi = max(k.z, 0.0);
  var fs = 0.0;
  var bs = 0.0;
  var c = 0u;
  var gf = vec3<f32>(0.0);
  var sq = 0.0;
  var gb = vec3<f32>(0.0);
  var push = vec3<f32>(0.0);
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2) {
      let r = sqrt(r2);
      fs += kernelW(r);
      c++;
      if (r2 > 0.0) {
        let gj = d * (kernelF(r) * m);
        gf += gj;
        sq += dot(gj, gj);
      }
    }`)}
  ${neighbourLoop('xi', wallBase, `
    let q = bpos[j];
    let d = xi - q.xyz;
    let r2 = dot(d, d);
    if (r2 < H2) {
      let r = sqrt(r2);
      bs += q.w * kernelW(r);
      c++;
      if (r2 > 0.0) {
        let gw = d * kernelF(r);
        gb += gw * (rho0 * q.w);
        // p_b - p_i = rho0 g . (x_b - x_i), with p_b >= 0.
        push += gw * (q.w * max(rho0 * dot(P.gravity.xyz, q.xyz - xi), -pi));
      }
    }`)}
  let rho = m * fs + rho0 * bs;
  rhoP[i] = vec2<f32>(rho, rhoP[i].y);
  let neighbours = f32(c) - 1.0;
  count[i] = neighbours;
  let denom = dot(gf + 2.0 * gb, gf + gb) + sq;
  var alpha = 0.0;
  if (denom > P.dfsph.w) { alpha = rho / denom; }
  fac[i] = vec4<f32>(gb, alpha);
  hyd[i] = vec4<f32>(push, neighbours);
  // The divergence solve's warm start: the last kappa^v in full, its increment for the first apply.
  k.y = max(k.y, 0.0);
  k.w = k.y / rho;
  kap[i] = k;
}`, 'main', 'dfsph.density');

    const forces = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> cellStart: array<u32>;
@group(0) @binding(5) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> acc: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> partials: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> ext: array<vec4<f32>>;
${pointerForce}
var<workgroup> tmp: array<vec4<f32>, ${WG}>;
var<workgroup> tmpExt: array<vec4<f32>, ${WG}>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>,
    @builtin(local_invocation_index) l: u32, @builtin(workgroup_id) wg: vec3<u32>) {
  tmp[l] = forceOf(g.x);
  // The height along -g, up and down, for the fluid's extent H (-1e30 past the last particle).
  var e = vec4<f32>(-1e30, -1e30, 0.0, 0.0);
  let gl = length(P.gravity.xyz);
  if (g.x < P.counts.x && gl > 0.0) {
    let h = -dot(P.gravity.xyz, pos[g.x].xyz) / gl;
    e = vec4<f32>(h, -h, 0.0, 0.0);
  }
  tmpExt[l] = e;
  workgroupBarrier();
  for (var s = ${WG / 2}u; s > 0u; s = s / 2u) {
    if (l < s) {
      tmp[l] = max(tmp[l], tmp[l + s]);
      tmpExt[l] = max(tmpExt[l], tmpExt[l + s]);
    }
    workgroupBarrier();
  }
  if (l == 0u) {
    partials[wg.x] = tmp[0];
    ext[wg.x] = tmpExt[0];
  }
}

fn forceOf(i: u32) -> vec4<f32> {
  if (i >= P.counts.x) { return vec4<f32>(0.0); }
  let xi = pos[i].xyz;
  let vi = vel[i].xyz;
  let rhoI = rhoP[i].x;
  let H2 = P.lower.w * P.lower.w;
  // Surface tension's acceleration, when on, is already in acc (surface_tension.js).
  var a = select(vec3<f32>(0.0), acc[i].xyz, P.density.w > 0.0);
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) { a += fluidViscosity(d, vi - vel[j].xyz, r2, kernelF(sqrt(r2)), rhoI, rhoP[j].x); }`)}
  if (P.visc.y > 0.0) {
    ${neighbourLoop('xi', wallBase, `
      let q = bpos[j];
      let d = xi - q.xyz;
      let r2 = dot(d, d);
      if (r2 < H2 && r2 > 0.0) { a += wallViscosity(d, vi, r2, kernelF(sqrt(r2)), q.w, rhoI); }`)}
  }
  a += P.gravity.xyz + pointerAccel(xi, vi);
  acc[i] = vec4<f32>(a, 0.0);
  return stepMaxima(a, vi, rhoI);
}`, 'main', 'dfsph.forces');

    // The step: the core's record_compression before the limit is read, the decision, the divergence
    // solve's start.
    const finish = pipeline(device, `${pre}
${stateStruct(false)}
${solveStruct}
@group(0) @binding(1) var<storage, read> partials: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> state: State;
@group(0) @binding(3) var<storage, read_write> dtLog: array<f32>;
@group(0) @binding(4) var<storage, read_write> solve: Solve;
@group(0) @binding(5) var<storage, read_write> args: array<u32>;
@group(0) @binding(6) var<storage, read> ext: array<vec4<f32>>;
var<workgroup> tmp: array<vec4<f32>, ${WG_REDUCE}>;
var<workgroup> tmpExt: array<vec4<f32>, ${WG_REDUCE}>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(local_invocation_index) l: u32) {
  var e = vec4<f32>(-1e30, -1e30, 0.0, 0.0);
  for (var k = l; k < ${groups}u; k = k + ${WG_REDUCE}u) { e = max(e, ext[k]); }
  tmpExt[l] = e;
${reducePartials(groups)}
  for (var s = ${WG_REDUCE / 2}u; s > 0u; s = s / 2u) {
    if (l < s) { tmpExt[l] = max(tmpExt[l], tmpExt[l + s]); }
    workgroupBarrier();
  }
  if (l != 0u) { return; }
  let largest = tmp[0].z;
  if (P.dfsphInt.y != 0u && solve.lastDt > 0.0 && largest > ${LIMIT_MAX_COMPRESSION} && largest > solve.lastLargest) {
    solve.limit = max(${LIMIT_SHRINK} * solve.lastDt, ${LIMIT_FLOOR} * P.step.z);
  }
  solve.lastLargest = largest;
  let extent = max(tmpExt[0].x + tmpExt[0].y, 0.0);
  pressureSpeed = sqrt(length(P.gravity.xyz) * extent);
  decide(tmp[0]);
  solve.dt = state.dt;
  let ok = state.code == 0u;
  solve.iter = 0u;
  solve.done = select(1u, 0u, ok);
  solve.phase = 0u;
  solve.cheb = 1u;
  solve.omega = 1.0;
  args[0] = select(0u, ${groups}u, ok);
}

var<private> pressureSpeed: f32;
${stepDecision('0.0', { pressureSpeed: 'pressureSpeed', limit: 'solve.limit', accepted: 'solve.fraction = dt / dtFree;' })}
`, 'main', 'dfsph.finish');

    // v* = v + dt (a + the walls' hydrostatic push); w: the neighbour count.
    const predict = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> acc: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> hyd: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read> state: State;
@group(0) @binding(6) var<storage, read_write> vs: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x || state.code != 0u) { return; }
  let rho = rhoP[i].x;
  let w = hyd[i];
  vs[i] = vec4<f32>(vel[i].xyz + (acc[i].xyz + w.xyz * (-P.eos.x / (rho * rho))) * state.dt, w.w);
}`, 'main', 'dfsph.predict');

    const apply = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> cellStart: array<u32>;
@group(0) @binding(3) var<storage, read> kap: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> fac: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> vs: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> state: State;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let H2 = P.lower.w * P.lower.w;
  let xi = pos[i].xyz;
  let ki = kap[i].w;
  var s = vec3<f32>(0.0);
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) { s += d * (kernelF(sqrt(r2)) * (ki + kap[j].w)); }`)}
  let dv = fac[i].xyz * (2.0 * ki) + s * P.gravity.w;
  let u = vs[i];
  vs[i] = vec4<f32>(u.xyz - dv * state.dt, u.w);
}`, 'main', 'dfsph.apply');

    // One Jacobi update of kappa^v (density: false, kap.y) or kappa (true, kap.x).
    const evaluateCode = (densitySolve) => `${pre}
${solveStruct}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> cellStart: array<u32>;
@group(0) @binding(3) var<storage, read> vs: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> fac: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(6) var<storage, read_write> kap: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> solve: Solve;
@group(0) @binding(8) var<storage, read_write> partials: array<vec4<f32>>;
${sumPerWorkgroup('evaluateOf')}

// Drho_i/Dt for v*: m sum_j (v*_i - v*_j) . grad W_ij + v*_i . g_b.
fn densityRate(i: u32, gb: vec3<f32>) -> f32 {
  let H2 = P.lower.w * P.lower.w;
  let xi = pos[i].xyz;
  let ui = vs[i].xyz;
  var s = 0.0;
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) { s += dot(ui - vs[j].xyz, d) * kernelF(sqrt(r2)); }`)}
  return P.gravity.w * s + dot(ui, gb);
}

// (max(s_i, 0), residual_i) after the update.
fn evaluateOf(i: u32) -> vec2<f32> {
  if (i >= P.counts.x) { return vec2<f32>(0.0); }
  let dt = solve.dt;
  let rho0 = P.eos.x;
  let rho = rhoP[i].x;
  let f = fac[i];
  var k = kap[i];
  let kappa = k.${densitySolve ? 'x' : 'y'};
  let last = k.w;
  var solved = true;
  var s = 0.0;
  ${densitySolve ? `
  // The present compression, at most ${MAX_CORRECTION_PER_STEP} rho0, as a share dt / dt_free of it.
  s = solve.fraction * min(rho - rho0, ${MAX_CORRECTION_PER_STEP} * rho0) + dt * densityRate(i, f.xyz);
  let scale = 1.0 / (dt * dt);` : `
  if (vs[i].w < f32(P.dfsphInt.x)) {
    solved = false;
  } else {
    let deficit = clamp(rho - rho0, -${MAX_CORRECTION_PER_STEP} * rho0, 0.0);
    s = densityRate(i, f.xyz) + (${EXPANSION_RECOVERY} / dt) * deficit;
  }
  let scale = 1.0 / dt;`}
  var change = P.density.y * s * f.w * scale;
  if (change * last < 0.0) { change *= ${REVERSAL_DAMPING}; }
  var raised = kappa + change;
  let omega = solve.omega;
  if (omega != 1.0) {
    let previous = kappa - last * rho;
    raised = omega * (raised - previous) + previous;
  }
  var next = 0.0;
  if (solved) { next = max(raised, 0.0); }
  k.w = (next - kappa) / rho;
  k.${densitySolve ? 'x' : 'y'} = next;
  kap[i] = k;
  var compression = 0.0;
  if (solved) { compression = max(s, 0.0); }
  return vec2<f32>(compression, select(compression, abs(s), next > 0.0));
}`;
    const evaluateDivergence = pipeline(device, evaluateCode(false), 'main', 'dfsph.evaluateDivergence');
    const evaluateDensity = pipeline(device, evaluateCode(true), 'main', 'dfsph.evaluateDensity');

    const checkCode = (first) => `${pre}
${solveStruct}
@group(0) @binding(1) var<storage, read> partials: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> solve: Solve;
@group(0) @binding(3) var<storage, read_write> args: array<u32>;
${solveCheck(groups, first, `
  let rho0 = P.eos.x;
  var tolerance = P.dfsph.x * rho0;
  var fewest = P.misc.y;
  var most = max(P.misc.y, P.misc.z);
  if (solve.phase == 0u) {
    tolerance = P.dfsph.y * rho0 / solve.dt;
    fewest = 1u;
    most = max(1u, P.misc.z);
  }
  ${first ? 'solve.first = residual;' : `
  // A weighted iterate worse than the solve's start: the weights start over.
  if (solve.omega != 1.0 && residual > solve.first) { solve.cheb = 0u; solve.omega = 1.0; }`}
  if (!(it < most && (it < fewest || residual > tolerance))) {
    solve.done = 1u;
    args[0] = 0u;
    return;
  }
  // Chebyshev's next weight (chebyshev_wang2015.h).
  let rho2 = P.dfsph.z;
  var omega = 1.0;
  if (rho2 > 0.0 && solve.cheb == ${CHEBYSHEV_DELAY}u) { omega = 2.0 / (2.0 - rho2); }
  if (rho2 > 0.0 && solve.cheb > ${CHEBYSHEV_DELAY}u) { omega = 4.0 / (4.0 - rho2 * solve.omega); }
  solve.omega = omega;
  solve.cheb = solve.cheb + 1u;`)}`;
    const checkFirst = pipeline(device, checkCode(true), 'main', 'dfsph.checkFirst');
    const checkNext = pipeline(device, checkCode(false), 'main', 'dfsph.checkNext');

    // Shared by between and final: a solve's end (its counters; whether it met its tolerance).
    const solveEnd = (phase) => `
    let cut = solve.done == 0u;  // stopped by the encoded count, not by its rule
    let it = solve.iter;
    solve.${phase}Most = max(solve.${phase}Most, it);
    solve.${phase}Sum = solve.${phase}Sum + it;
    if (cut) { solve.${phase}Short = solve.${phase}Short + 1u; }`;

    const between = pipeline(device, `${pre}
${stateStruct(false)}
${solveStruct}
@group(0) @binding(1) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read> fac: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> kap: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> solve: Solve;
@group(0) @binding(5) var<storage, read_write> args: array<u32>;
@group(0) @binding(6) var<storage, read> state: State;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (state.code != 0u) { return; }
  if (i == 0u) {
    ${solveEnd('div')}
    solve.divDone = select(1u, 0u, cut);
    solve.divConverged = select(0u, 1u, solve.residual <= P.dfsph.y * P.eos.x / state.dt);
    solve.divIter = it;
    solve.iter = 0u;
    solve.done = 0u;
    solve.phase = 1u;
    solve.cheb = 1u;
    solve.omega = 1.0;
    args[0] = ${groups}u;
  }
  if (i >= P.counts.x) { return; }
  let rho = rhoP[i].x;
  var k = kap[i];
  k.y -= k.w * rho;  // the divergence solve's last increment was not applied
  // The density solve's warm start: half the last kappa, none at a wall (g_b != 0).
  let gb = fac[i].xyz;
  let warm = select(0.5, ${WALL_DENSITY_WARM_START}, dot(gb, gb) > 0.0);
  k.x = warm * max(k.x, 0.0);
  k.w = k.x / rho;
  kap[i] = k;
}`, 'main', 'dfsph.between');

    const final = pipeline(device, `${pre}
${stateStruct(true)}
${solveStruct}
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> vs: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> kap: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> rhoP: array<vec2<f32>>;
@group(0) @binding(6) var<storage, read_write> state: State;
@group(0) @binding(7) var<storage, read_write> solve: Solve;
@group(0) @binding(8) var<storage, read> xsphDv: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (state.code != 0u) { return; }
  let dt = state.dt;
  if (i == 0u) {
    ${solveEnd('den')}
    solve.steps = solve.steps + 1u;
    solve.reached = solve.error / P.eos.x;
    // The step limit (convergence_dt.h), unless a solve was cut short by the encoded count.
    let converged = solve.residual <= P.dfsph.x * P.eos.x && solve.divConverged != 0u;
    if (P.dfsphInt.y == 0u) {
      solve.limit = ${NO_LIMIT};
    } else if (!cut && solve.divDone != 0u) {
      if (!converged) {
        solve.limit = max(${LIMIT_SHRINK} * dt, ${LIMIT_FLOOR} * P.step.z);
      } else if (solve.limit < ${NO_LIMIT} && 4u * it <= P.misc.z) {
        solve.limit = solve.limit * ${LIMIT_GROW};
        if (solve.limit > P.step.z) { solve.limit = ${NO_LIMIT}; }
      }
    }
    solve.lastDt = dt;
  }
  if (i >= P.counts.x) { return; }
  let rho = rhoP[i].x;
  var k = kap[i];
  k.x -= k.w * rho;  // the density solve's last increment was not applied
  let p = rho * (k.x + k.y);
  k.z = p;
  k.w = 0.0;
  kap[i] = k;
  rhoP[i] = vec2<f32>(rho, p);
  let v = vs[i].xyz;
  // XSPH moves the particle with v + dv, its velocity stays v (xsph.js).
  let x = pos[i].xyz + (v + select(vec3<f32>(0.0), xsphDv[i].xyz, P.pbf.w > 0.0)) * dt;
  vel[i] = vec4<f32>(v, rho);
  pos[i] = vec4<f32>(x, pos[i].w);
  if (!insideEscapeBox(x)) { atomicStore(&state.escaped, 1u); }
}`, 'main', 'dfsph.final');

    const undo = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> vOld: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> state: State;
@group(0) @binding(5) var<storage, read> xsphDv: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x || state.escaped == 0u || state.code != 0u) { return; }
  pos[i] = vec4<f32>(pos[i].xyz - (vel[i].xyz + select(vec3<f32>(0.0), xsphDv[i].xyz, P.pbf.w > 0.0)) * state.dt, pos[i].w);
  vel[i] = vOld[i];
}`, 'main', 'dfsph.undo');

    // The start's kappa^v = p / rho (after the first density pass).
    const startPass = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(2) var<storage, read_write> kap: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let k = kap[i];
  kap[i] = vec4<f32>(0.0, k.z / rhoP[i].x, k.z, 0.0);
}`, 'main', 'dfsph.start');

    const make = (pipe, bufs, count) => ({ pipe, group: bindGroup(device, pipe, bufs), count });
    const evaluateBufs = [b.params, b.pos, b.cellStart, own.vs, own.fac, b.rhoP, own.kap, own.solve, b.partials];
    const checkBufs = [b.params, b.partials, own.solve, own.args];
    this.density = make(density, [b.params, b.pos, b.cellStart, b.bpos, b.rhoP, b.count, own.kap, own.fac, own.hyd], groups);
    this.head = [
      this.density,
      make(forces, [b.params, b.pos, b.vel, b.rhoP, b.cellStart, b.bpos, b.acc, b.partials, own.ext], groups),
      make(finish, [b.params, b.partials, b.state, b.dtLog, own.solve, own.args, own.ext], 1),
      make(predict, [b.params, b.vel, b.acc, own.hyd, b.rhoP, b.state, own.vs], groups),
    ];
    this.apply = make(apply, [b.params, b.pos, b.cellStart, own.kap, own.fac, own.vs, b.state], groups);
    this.evaluate = [make(evaluateDivergence, evaluateBufs, groups), make(evaluateDensity, evaluateBufs, groups)];
    this.checkFirst = make(checkFirst, checkBufs, 1);
    this.checkNext = make(checkNext, checkBufs, 1);
    this.between = make(between, [b.params, b.rhoP, own.fac, own.kap, own.solve, own.args, b.state], groups);
    this.tail = [
      make(final, [b.params, b.pos, b.vel, own.vs, own.kap, b.rhoP, b.state, own.solve, b.xsphDv], groups),
      make(undo, [b.params, b.pos, b.vel, own.vOld, b.state, b.xsphDv], groups),
    ];
    this.startPass = make(startPass, [b.params, b.rhoP, own.kap], groups);
    /// Iterations encoded per step of the divergence and the density solve (adapt() sets them).
    this.iterations = { divergence: 0, density: 0 };
  }

  /// Sets the constants the solver reads from `setup` (gpuSetupJson()) into the parameter block `f32`/`u32`
  /// and the encoded iteration counts' range.
  setConstants(setup, f32, u32, P) {
    f32[P.density + 1] = stableRelaxation(RELAXATION, setup);  // the Jacobi relaxation, lowered at large supports
    const sv = setup.solver;
    const lattice = restLattice(setup);
    this.minIterations = Math.max(0, sv.minIterations);
    this.maxIterations = Math.max(this.minIterations, sv.maxIterations, 1);
    u32[P.misc + 1] = this.minIterations;
    u32[P.misc + 2] = this.maxIterations;
    f32.set([sv.maxDensityError, sv.maxDivergenceError, sv.chebyshevRho * sv.chebyshevRho, 1e-6 * lattice.squares], P.dfsph);
    // A particle with fewer than 3/4 of the rest lattice's neighbours sits at a free surface.
    u32.set([Math.ceil(0.75 * lattice.count), sv.adaptiveDt ? 1 : 0, 0, 0], P.dfsphInt);
    // Starts from what a tank at rest and the small dam breaks take in the core: 12 divergence and 4
    // density iterations; adapt() follows the scene from there.
    const clamp = (k, lo) => Math.min(this.maxIterations, Math.max(lo, k));
    this.iterations = {
      divergence: clamp(this.iterations.divergence || 12, 1),
      density: clamp(this.iterations.density || 4, Math.max(1, this.minIterations)),
    };
  }

  /// The initial state: writes the pressures (Pa, one per particle in the upload's order) the first step
  /// warm-starts from, records the grid build with them in tow, the density pass and kappa^v = p / rho,
  /// kappa = 0.
  start(encoder, grid, pressures) {
    const n = this.n, kap = new Float32Array(n * 4);
    for (let i = 0; i < n; ++i) kap[i * 4 + 2] = pressures[i];
    this.device.queue.writeBuffer(this.own.kap, 0, kap);
    grid.encode(encoder);
    grid.encodeReorder(encoder, this.own.kap);
    run(encoder, [this.density, this.startPass]);
  }

  /// Zeroes the warm starts and removes the step limit: the state of a solver made at a runtime switch.
  reset() {
    const q = this.device.queue;
    q.writeBuffer(this.own.kap, 0, new Float32Array(this.n * 4));
    const init = new ArrayBuffer(DFSPH_SOLVE_BYTES);
    new Float32Array(init, 32, 1)[0] = NO_LIMIT;  // solve.limit
    q.writeBuffer(this.own.solve, 0, init);
  }

  /// Zeroes the batch's counters before a batch (the step limit and the last step's values stay).
  resetBatch() {
    this.device.queue.writeBuffer(this.own.solve, DFSPH_BATCH_OFFSET, new Uint32Array((DFSPH_SOLVE_BYTES - DFSPH_BATCH_OFFSET) / 4));
  }

  /// The batch's solver figures from a readback of the solve block's batch counters (a Uint32Array of
  /// (DFSPH_SOLVE_BYTES - DFSPH_BATCH_OFFSET) / 4 words), and adapts the encoded counts: twice as many where
  /// steps needed more than were encoded; otherwise towards twice the most used plus 2, by at most a quarter
  /// per batch. Returns {most, short, mean, encoded, divergence: {most, short, mean, encoded}, reached}.
  adapt(batch) {
    const [divMost, divShort, divSum, steps, denMost, denShort, denSum] = batch;
    const reached = new Float32Array(batch.buffer, batch.byteOffset + 7 * 4, 1)[0];
    const out = {
      most: denMost, short: denShort, mean: steps ? denSum / steps : 0, encoded: this.iterations.density,
      divergence: { most: divMost, short: divShort, mean: steps ? divSum / steps : 0, encoded: this.iterations.divergence },
      reached,
    };
    this.iterations = {
      divergence: adaptIterations(this.iterations.divergence, { most: divMost, short: divShort, steps }, 1, this.maxIterations),
      density: adaptIterations(this.iterations.density, { most: denMost, short: denShort, steps }, Math.max(1, this.minIterations), this.maxIterations),
    };
    return out;
  }

  /// Records one step (the grid build included) into `encoder`; `grid`: the GridSort; `afterDensity`: the
  /// passes to run after the density pass (surface tension, XSPH; an object with encode(encoder)), or null.
  encode(encoder, grid, afterDensity = null) {
    const b = this.b, own = this.own, bytes = this.n * 16;
    grid.encode(encoder);
    grid.encodeReorder(encoder, own.kap);  // kappa, kappa^v and the last pressure follow the particles
    encoder.copyBufferToBuffer(b.vel, 0, own.vOld, 0, bytes);
    run(encoder, this.head.slice(0, 1));
    afterDensity?.encode(encoder);
    run(encoder, this.head.slice(1));
    this.solve(encoder, 0, this.iterations.divergence);
    run(encoder, [this.between]);
    this.solve(encoder, 1, this.iterations.density);
    run(encoder, this.tail);
  }

  // One solve: the warm start's apply, the first evaluation, then `iterations` apply-evaluate-check rounds,
  // all dispatched indirectly (0 workgroups once the check has stopped the solve).
  solve(encoder, phase, iterations) {
    const args = this.own.args;
    indirect(encoder, this.apply, args);
    indirect(encoder, this.evaluate[phase], args);
    run(encoder, [this.checkFirst]);
    for (let k = 0; k < iterations; ++k) {
      indirect(encoder, this.apply, args);
      indirect(encoder, this.evaluate[phase], args);
      run(encoder, [this.checkNext]);
    }
  }

  /// Frees the solver's own buffers.
  destroy() {
    for (const x of Object.values(this.own)) x.destroy();
  }
}

const run = (encoder, list) => encodeDispatches(encoder, list, 'count');
const indirect = encodeIndirect;
