// The PBF step after the grid build, as the core's pbf solver takes it (solvers/pbf_macklin2013.cpp:
// M. Macklin & M. Mueller (2013), "Position based fluids", ACM TOG 32(4), 104, Algorithm 1):
//   density     rho_i = m sum_j W_ij + rho0 sum_b V_b W_ib at the step's start; neighbour count for display
//   forces      gravity, Monaghan's artificial viscosity, the walls' hydrostatic pressure beyond the
//               mirrored one, -(rho0 / rho_i^2) sum_b V_b max(rho0 g . (x_b - x_i), 0) grad W_ib, and the
//               pointer force (per workgroup the largest |v|^2, |a|^2, compression, non-finite accelerations)
//   finish      dt = min(dt_max, 0.25 sqrt(h / a_max), cfl h / v_max), the blow-up tests, the dt log
//   predict     v += dt a, x* = x + dt v; then the grid is rebuilt at x* (the step's neighbour lists: a pair
//               counts while it is within H at x* and at the present positions)
//   evaluate    C_i = rho_i / rho0 - 1 at the present positions, the projected relaxed Jacobi update of the
//               accumulated multiplier lambda_i <- min(lambda_i - 0.5 C_i / (sum_k |grad_k C_i|^2 + eps), 0)
//               and its increment dl_i; per workgroup the sums of max(C_i, 0) and of the complementarity
//               residual (|C_i| where lambda_i < 0, max(C_i, 0) where lambda_i = 0)
//   check       mean residual and compression; the solve goes on while it < solver.min_iterations or
//               (it < solver.max_iterations and residual > solver.max_density_error): otherwise the
//               indirect dispatch arguments of the later iterations become 0 workgroups
//   correct     dx_i = sum_j (m / rho0) (dl_i + dl_j) grad W_ij + sum_b V_b 2 dl_i grad W_ib (walls mirror
//               lambda), x* += dx, v += dx / dt; positions ping-pong between pos and posSorted
//   finalize    positions back in pos, lambda without the last (unapplied) increment, p = -rho^2 lambda /
//               (rho0 dt^2), the escape test
//   vorticity   omega_i = sum_j V_j (v_i - v_j) x grad W_ij; eta_i = sum_j V_j (|omega_j| - |omega_i|) grad W_ij,
//   smooth      v_i += dt eps_v (eta / |eta|) x omega_i + c sum_j V_j (v_j - v_i) W_ij (XSPH), V_j = m / rho_j
//   undo        the step's start state when a particle left the domain
// A step encodes `iterations` corrections (at most solver.max_iterations); the check makes the unneeded ones
// empty on the GPU. The batch's readback brings the largest iteration count used and the number of steps
// that needed more than were encoded, from which adapt() sets the count of the next batch: no readback
// per step.
//
//     const p = new PbfPasses(device, dim, buffers, n, nb);
//     p.setConstants(setup, f32, u32, P);   // into the parameter block's views
//     p.encode(encoder, grid);   // one step, grid builds included
//     p.adapt(solve);            // after the batch's readback (the Solve block, SOLVE_BYTES)
import { WG, WG_REDUCE, MAX_BATCH, prelude, encodeDispatches, neighbourLoop, pipeline, bindGroup, sumPerWorkgroup, solveCheck, restLattice, encodeIndirect, adaptIterations, stableRelaxation } from './common.js';
import { stateStruct, maxPerWorkgroup, reducePartials, stepDecision, pointerForce, summationDensity } from './wcsph.js';

/// Bytes of the solve block read back with each batch.
export const SOLVE_BYTES = 32;

/// eps / S0 (constraint force mixing) and the Jacobi relaxation of the multiplier, as the core's.
const CFM = 0.01, RELAXATION = 0.5;

const solveStruct = /* wgsl */ `
struct Solve {
  iter: u32, done: u32, maxIter: u32, capped: u32,   // this step's corrections, converged; batch: most, steps short
  sumIter: u32, steps: u32, residual: f32, error: f32, // batch: corrections, steps; last check's mean residual, compression
}`;

/// The PBF passes of one step. `b`: params, pos, vel (w: density), posSorted (scratch), acc, rhoP, count,
/// keys, cellStart, bpos (w: volume), partials, state, dtLog; the solver's own buffers are made here.
export class PbfPasses {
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
      xPred: buf(n * 16, 'pbf.xPred'), vPred: buf(n * 16, 'pbf.vPred'), lam: buf(n * 8, 'pbf.lambda'),
      omega: buf(n * 16, 'pbf.omega'), dv: buf(n * 16, 'pbf.dv'), solve: buf(SOLVE_BYTES, 'pbf.solve'),
      args: buf(16, 'pbf.args', usage | GPUBufferUsage.INDIRECT),
    });
    device.queue.writeBuffer(own.args, 0, new Uint32Array([groups, 1, 1, 0]));

    const density = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> cellStart: array<u32>;
@group(0) @binding(3) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> rhoP: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> count: array<f32>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let sums = summationDensity(pos[i].xyz);
  rhoP[i] = vec2<f32>(sums.x, rhoP[i].y);
  count[i] = sums.y;
}
${summationDensity(fluidBase, wallBase)}`, 'main', 'pbf.density');

    const forces = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> cellStart: array<u32>;
@group(0) @binding(5) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> acc: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> partials: array<vec4<f32>>;
${pointerForce}
${maxPerWorkgroup('forceOf')}

fn forceOf(i: u32) -> vec4<f32> {
  if (i >= P.counts.x) { return vec4<f32>(0.0); }
  let xi = pos[i].xyz;
  let vi = vel[i].xyz;
  let rhoI = rhoP[i].x;
  let H2 = P.lower.w * P.lower.w;
  let h = P.upper.w;
  let m = P.gravity.w;
  let rho0 = P.eos.x;
  let gravity = P.gravity.xyz;
  // Surface tension's acceleration, when on, is already in acc (surface_tension.js).
  var a = select(vec3<f32>(0.0), acc[i].xyz, P.density.w > 0.0);
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) { a += fluidViscosity(d, vi - vel[j].xyz, r2, kernelF(sqrt(r2)), rhoI, rhoP[j].x); }`)}
  var hydro = vec3<f32>(0.0);
  ${neighbourLoop('xi', wallBase, `
    let q = bpos[j];
    let d = xi - q.xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) {
      let F = kernelF(sqrt(r2));
      a += wallViscosity(d, vi, r2, F, q.w, rhoI);
      let dp = max(rho0 * dot(gravity, q.xyz - xi), 0.0);
      if (dp > 0.0) { hydro += d * (F * q.w * dp); }
    }`)}
  a += gravity - hydro * (rho0 / (rhoI * rhoI)) + pointerAccel(xi, vi);
  acc[i] = vec4<f32>(a, 0.0);
  return stepMaxima(a, vi, rhoI);
}`, 'main', 'pbf.forces');

    const finish = pipeline(device, `${pre}
${stateStruct(false)}
${solveStruct}
@group(0) @binding(1) var<storage, read> partials: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> state: State;
@group(0) @binding(3) var<storage, read_write> dtLog: array<f32>;
@group(0) @binding(4) var<storage, read_write> solve: Solve;
@group(0) @binding(5) var<storage, read_write> args: array<u32>;
var<workgroup> tmp: array<vec4<f32>, ${WG_REDUCE}>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(local_invocation_index) l: u32) {
${reducePartials(groups)}
  if (l != 0u) { return; }
  decide(tmp[0]);
  // The solve of this step starts (or, after a failure, every pass of it is empty).
  let ok = state.code == 0u;
  solve.iter = 0u;
  solve.done = select(1u, 0u, ok);
  args[0] = select(0u, ${groups}u, ok);
}

${stepDecision('0.0')}
`, 'main', 'pbf.finish');

    const predict = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> acc: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> state: State;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x || state.code != 0u) { return; }
  let dt = state.dt;
  let v = vel[i].xyz + acc[i].xyz * dt;
  vel[i] = vec4<f32>(v, vel[i].w);
  pos[i] = vec4<f32>(pos[i].xyz + v * dt, pos[i].w);
}`, 'main', 'pbf.predict');


    // The step's neighbour test: within H at the predicted positions (the core's lists) and now.
    const listed = (xp, other, body) => `
    let dp = ${xp} - ${other}.xyz;
    if (dot(dp, dp) < H2) { ${body} }`;
    const evaluate = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> xPred: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> cellStart: array<u32>;
@group(0) @binding(4) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> rhoP: array<vec2<f32>>;
@group(0) @binding(6) var<storage, read_write> lam: array<vec2<f32>>;
@group(0) @binding(7) var<storage, read_write> partials: array<vec4<f32>>;
${sumPerWorkgroup('evaluateOf')}

// (max(C_i, 0), residual_i) after the multiplier update.
fn evaluateOf(i: u32) -> vec2<f32> {
  if (i >= P.counts.x) { return vec2<f32>(0.0); }
  let H2 = P.lower.w * P.lower.w;
  let rho0 = P.eos.x;
  let vm = P.gravity.w / rho0;
  let xi = pos[i].xyz;
  let pi = xPred[i].xyz;
  var fs = 0.0;
  var bs = 0.0;
  var sq = 0.0;
  var gf = vec3<f32>(0.0);
  var gb = vec3<f32>(0.0);
  ${neighbourLoop('pi', fluidBase, listed('pi', 'xPred[j]', `
      let d = xi - pos[j].xyz;
      let r2 = dot(d, d);
      if (r2 < H2) {
        let r = sqrt(r2);
        fs += kernelW(r);
        if (r2 > 0.0) {
          let gj = d * (kernelF(r) * vm);
          gf += gj;
          sq += dot(gj, gj);
        }
      }`))}
  ${neighbourLoop('pi', wallBase, `
    let q = bpos[j];
    ${listed('pi', 'q', `
      let d = xi - q.xyz;
      let r2 = dot(d, d);
      if (r2 < H2) {
        let r = sqrt(r2);
        bs += q.w * kernelW(r);
        if (r2 > 0.0) { gb += d * (kernelF(r) * q.w); }
      }`)}`)}
  let rho = P.gravity.w * fs + rho0 * bs;
  rhoP[i] = vec2<f32>(rho, rhoP[i].y);
  let c = rho / rho0 - 1.0;
  let denom = max(dot(gf + 2.0 * gb, gf + gb), 0.0) + sq + P.pbf.y;
  let old = lam[i].x;
  let next = min(old - P.density.y * c / denom, 0.0);
  lam[i] = vec2<f32>(next, next - old);
  let compression = max(c, 0.0);
  return vec2<f32>(compression, select(compression, abs(c), next < 0.0));
}`, 'main', 'pbf.evaluate');

    const checkCode = (first) => `${pre}
${solveStruct}
@group(0) @binding(1) var<storage, read> partials: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> solve: Solve;
@group(0) @binding(3) var<storage, read_write> args: array<u32>;
${solveCheck(groups, first, `
  let more = it < P.misc.z && (it < P.misc.y || residual > P.pbf.x);
  if (!more) {
    solve.done = 1u;
    args[0] = 0u;
  }`)}`;
    const checkFirst = pipeline(device, checkCode(true), 'main', 'pbf.checkFirst');
    const checkNext = pipeline(device, checkCode(false), 'main', 'pbf.checkNext');

    const correct = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read> posIn: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> posOut: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> xPred: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> cellStart: array<u32>;
@group(0) @binding(6) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> lam: array<vec2<f32>>;
@group(0) @binding(8) var<storage, read> state: State;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let H2 = P.lower.w * P.lower.w;
  let vm = P.gravity.w / P.eos.x;
  let x = posIn[i];
  let xi = x.xyz;
  let pi = xPred[i].xyz;
  let li = lam[i].y;
  var dx = vec3<f32>(0.0);
  ${neighbourLoop('pi', fluidBase, listed('pi', 'xPred[j]', `
      let d = xi - posIn[j].xyz;
      let r2 = dot(d, d);
      let s = li + lam[j].y;
      if (r2 < H2 && r2 > 0.0 && s != 0.0) { dx += d * (kernelF(sqrt(r2)) * vm * s); }`))}
  if (li != 0.0) {
    ${neighbourLoop('pi', wallBase, `
      let q = bpos[j];
      ${listed('pi', 'q', `
        let d = xi - q.xyz;
        let r2 = dot(d, d);
        if (r2 < H2 && r2 > 0.0) { dx += d * (kernelF(sqrt(r2)) * q.w * 2.0 * li); }`)}`)}
  }
  posOut[i] = vec4<f32>(xi + dx, x.w);
  let v = vel[i];
  vel[i] = vec4<f32>(v.xyz + dx / state.dt, v.w);  // v = (x* - x) / dt, kept up to date
}`, 'main', 'pbf.correct');

    const finalize = pipeline(device, `${pre}
${stateStruct(true)}
${solveStruct}
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> posB: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read_write> lam: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read_write> rhoP: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> state: State;
@group(0) @binding(7) var<storage, read_write> solve: Solve;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (state.code != 0u) { return; }
  let it = solve.iter;
  if (i == 0u) {
    solve.steps = solve.steps + 1u;
    solve.sumIter = solve.sumIter + it;
    solve.maxIter = max(solve.maxIter, it);
    if (solve.done == 0u) { solve.capped = solve.capped + 1u; }
  }
  if (i >= P.counts.x) { return; }
  // After an odd number of corrections the positions are in the second buffer.
  var x = pos[i];
  if ((it & 1u) == 1u) {
    x = posB[i];
    pos[i] = x;
  }
  let lambda = lam[i].x - lam[i].y;  // the last evaluation's increment was not applied
  lam[i] = vec2<f32>(lambda, 0.0);
  let rho = rhoP[i].x;
  let dt = state.dt;
  rhoP[i] = vec2<f32>(rho, -rho * rho * lambda / (P.eos.x * dt * dt));
  vel[i] = vec4<f32>(vel[i].xyz, rho);
  if (!insideEscapeBox(x.xyz)) { atomicStore(&state.escaped, 1u); }
}`, 'main', 'pbf.finalize');

    const vorticity = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> cellStart: array<u32>;
@group(0) @binding(5) var<storage, read_write> omega: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let H2 = P.lower.w * P.lower.w;
  let m = P.gravity.w;
  let xi = pos[i].xyz;
  let vi = vel[i].xyz;
  var om = vec3<f32>(0.0);
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) { om += cross(vi - vel[j].xyz, d * (kernelF(sqrt(r2)) * m / rhoP[j].x)); }`)}
  omega[i] = vec4<f32>(om, 0.0);
}`, 'main', 'pbf.vorticity');

    const smooth = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> cellStart: array<u32>;
@group(0) @binding(5) var<storage, read> omega: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> dv: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read> state: State;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let H2 = P.lower.w * P.lower.w;
  let m = P.gravity.w;
  let vort = P.pbf.z > 0.0;
  let c = P.pbf.w;
  let xi = pos[i].xyz;
  let vi = vel[i].xyz;
  let om = omega[i].xyz;
  let wi = length(om);
  var eta = vec3<f32>(0.0);
  var s = vec3<f32>(0.0);
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2) {
      let r = sqrt(r2);
      let vj = m / rhoP[j].x;
      if (vort && r2 > 0.0) { eta += d * (kernelF(r) * vj * (length(omega[j].xyz) - wi)); }
      if (c > 0.0) { s += (vel[j].xyz - vi) * (vj * kernelW(r)); }
    }`)}
  var change = s * c;
  let le = length(eta);
  if (vort && le > 0.0) { change += cross(eta / le, om) * (P.pbf.z * state.dt); }
  dv[i] = vec4<f32>(change, 0.0);
}`, 'main', 'pbf.smooth');

    const apply = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> dv: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> state: State;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x || state.code != 0u) { return; }
  let v = vel[i];
  vel[i] = vec4<f32>(v.xyz + dv[i].xyz, v.w);
}`, 'main', 'pbf.apply');

    const undo = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> xPred: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> vPred: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read> acc: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> state: State;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x || state.escaped == 0u || state.code != 0u) { return; }
  let dt = state.dt;
  let x = xPred[i];
  let v = vPred[i];
  pos[i] = vec4<f32>(x.xyz - v.xyz * dt, x.w);
  vel[i] = vec4<f32>(v.xyz - acc[i].xyz * dt, v.w);
}`, 'main', 'pbf.undo');

    const make = (pipe, bufs, count) => ({ pipe, group: bindGroup(device, pipe, bufs), count });
    const posB = b.posSorted;
    this.start = [
      make(density, [b.params, b.pos, b.cellStart, b.bpos, b.rhoP, b.count], groups),
      make(forces, [b.params, b.pos, b.vel, b.rhoP, b.cellStart, b.bpos, b.acc, b.partials], groups),
      make(finish, [b.params, b.partials, b.state, b.dtLog, own.solve, own.args], 1),
      make(predict, [b.params, b.pos, b.vel, b.acc, b.state], groups),
    ];
    /// The density pass alone, for the initial state's densities.
    this.densityOnly = this.start.slice(0, 1);
    const evaluateOn = (p) => make(evaluate, [b.params, p, own.xPred, b.cellStart, b.bpos, b.rhoP, own.lam, b.partials], groups);
    const correctFrom = (src, dst) => make(correct, [b.params, src, dst, b.vel, own.xPred, b.cellStart, b.bpos, own.lam, b.state], groups);
    this.evaluate = [evaluateOn(b.pos), evaluateOn(posB)];
    this.correct = [correctFrom(b.pos, posB), correctFrom(posB, b.pos)];
    this.checkFirst = make(checkFirst, [b.params, b.partials, own.solve, own.args], 1);
    this.checkNext = make(checkNext, [b.params, b.partials, own.solve, own.args], 1);
    this.finalize = make(finalize, [b.params, b.pos, posB, own.lam, b.rhoP, b.vel, b.state, own.solve], groups);
    this.vorticity = make(vorticity, [b.params, b.pos, b.vel, b.rhoP, b.cellStart, own.omega], groups);
    this.smooth = make(smooth, [b.params, b.pos, b.vel, b.rhoP, b.cellStart, own.omega, own.dv, b.state], groups);
    this.apply = make(apply, [b.params, b.vel, own.dv, b.state], groups);
    this.undo = make(undo, [b.params, b.pos, b.vel, own.xPred, own.vPred, b.acc, b.state], groups);
    /// Corrections encoded per step (adapt() sets it from the readback; 0 until setConstants()).
    this.iterations = 0;
  }

  /// Sets the constants the solver reads from `setup` (gpuSetupJson()) into the parameter block `f32`/`u32`
  /// and the encoded iteration count's range.
  setConstants(setup, f32, u32, P) {
    f32[P.density + 1] = stableRelaxation(RELAXATION, setup);  // the Jacobi relaxation, lowered at large supports
    const sv = setup.solver;
    this.minIterations = Math.max(0, sv.minIterations);
    this.maxIterations = Math.max(this.minIterations, sv.maxIterations, 1);
    u32[P.misc + 1] = this.minIterations;
    u32[P.misc + 2] = this.maxIterations;
    // S0 = sum_j |m grad W_ij / rho0|^2 over the rest lattice around a particle (pressure_solver.h).
    const s0 = restLattice(setup).squares / (setup.restDensity * setup.restDensity);
    f32.set([sv.maxDensityError, CFM * s0, sv.vorticityConfinement, setup.viscosity.xsph], P.pbf);
    this.vorticityOn = sv.vorticityConfinement > 0;
    this.xsphOn = setup.viscosity.xsph > 0;
    // A start of 16: the tank at rest at 1% takes 16 in the core (test_solver_pbf.cpp); adapt() follows the
    // scene from there.
    const start = this.iterations === 0 ? 16 : this.iterations;
    this.iterations = Math.min(this.maxIterations, Math.max(this.minIterations, 1, start));
  }

  /// Sets the next batch's iteration count from a batch's solve block (Uint32Array view of SOLVE_BYTES):
  /// twice as many where steps needed more than were encoded; otherwise towards twice the most used plus 2
  /// (a tank at rest takes 2 to 10 from step to step), by at most a quarter per batch.
  adapt(solve) {
    const batch = { most: solve[2], short: solve[3], steps: solve[5] };
    this.iterations = adaptIterations(this.iterations, batch, Math.max(1, this.minIterations), this.maxIterations);
  }

  /// Records one step (both grid builds included) into `encoder`; `grid`: the GridSort; `afterDensity`: the
  /// passes to run after the density pass (surface tension, XSPH; an object with encode(encoder)), or null.
  encode(encoder, grid, afterDensity = null) {
    const b = this.b, own = this.own, bytes = this.n * 16;
    grid.encode(encoder);
    run(encoder, this.start.slice(0, 1));
    afterDensity?.encode(encoder);
    run(encoder, this.start.slice(1));
    grid.encode(encoder);
    grid.encodeReorder(encoder, b.acc);  // the accelerations follow the particles (the undo pass needs them)
    encoder.copyBufferToBuffer(b.pos, 0, own.xPred, 0, bytes);
    encoder.copyBufferToBuffer(b.vel, 0, own.vPred, 0, bytes);
    encoder.clearBuffer(own.lam, 0, this.n * 8);
    indirect(encoder, this.evaluate[0], own.args);
    run(encoder, [this.checkFirst]);
    for (let k = 1; k <= this.iterations; ++k) {
      indirect(encoder, this.correct[(k - 1) & 1], own.args);
      indirect(encoder, this.evaluate[k & 1], own.args);
      run(encoder, [this.checkNext]);
    }
    const tail = [this.finalize];
    if (this.vorticityOn) tail.push(this.vorticity);
    if (this.vorticityOn || this.xsphOn) tail.push(this.smooth, this.apply);
    tail.push(this.undo);
    run(encoder, tail);
  }

  /// Frees the solver's own buffers.
  destroy() {
    for (const x of Object.values(this.own)) x.destroy();
  }
}

const run = (encoder, list) => encodeDispatches(encoder, list, 'count');
const indirect = encodeIndirect;
