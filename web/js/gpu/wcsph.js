// The WCSPH step after the grid build, as the core's wcsph solver takes it (solvers/wcsph_monaghan1994.cpp,
// density_diffusion_fourtakas2019.h, world_density.cpp, world_forces.cpp, world_time_step.cpp):
//   density      rho_i = m sum_j W_ij + rho0 sum_b V_b W_ib (summation, delta = 0; also kept in vel.w so that
//                a delta switched on continues from it) or the evolved density in vel.w (continuity,
//                delta > 0), p_i = EoS(rho_i); neighbour count for display
//   wallDensity  rho_b = rho0 + s_b (m sum_j W_bj - rest part_b) + offset_b, p_b = max(EoS(rho_b), 0) where
//                rho_b > rho0, stored as s_b p_b / rho_b^2
//   forces       gravity, the fluid viscosity (Monaghan's artificial one with its 0.01 h^2 term, Morris's
//                laminar one, or none) and the walls' artificial viscosity, the
//                symmetric pressure force with the walls' own pressure, the pointer force
//                (and per workgroup the largest |v|^2, |a|^2 and compression, non-finite accelerations)
//   finish       dt = min(dt_max, 0.25 sqrt(h / a_max), cfl h / (c0 + v_max)), the blow-up tests, the dt log
//   rate         (delta > 0 only) drho_i/dt of the continuity equation with the delta-SPH diffusion term in
//                the hydrostatic form of Fourtakas et al. (2019), for the drift velocities u = v + dt a and
//                the present positions: m sum_j u_ij . grad W_ij + rho0 sum_b V_b u_i . grad W_ib + D_i
//   integrate    symplectic Euler (v += a dt, x += v dt; with delta > 0 rho += dt drho/dt, p = EoS(rho)) and
//                the escape test; undo restores the last good state when a particle left the domain
//                (finish, or the batch's readback, then stops)
// Nothing is read back: dt stays on the GPU (state.dt) and each step's dt goes to the log the frame reads.
//
//     const w = new WcsphPasses(device, dim, buffers, n, nb);
//     w.encode(encoder);      // one step after GridSort.encode
import { WG, WG_REDUCE, MAX_BATCH, VISCOSITY, prelude, encodeDispatches, neighbourLoop, pipeline, bindGroup } from './common.js';

/// Failure codes in state.code (0: running).
export const FAILURE = { density: 1, acceleration: 2, dt: 3, escaped: 4 };

/// WGSL of the state block: failure code, steps taken in this batch, escape flag, dt and the values behind
/// a failure.
export const stateStruct = (atomicEscape) => /* wgsl */ `
struct State {
  code: u32, steps: u32, escaped: ${atomicEscape ? 'atomic<u32>' : 'u32'}, pad: u32,
  dt: f32, vmax: f32, amax: f32, errmax: f32,
}`;

/// WGSL: an entry point `main` that writes the largest of `perParticle(i)` (a vec4<f32> function) over each
/// workgroup's particles to partials[workgroup] (needs a `partials` array).
export const maxPerWorkgroup = (perParticle) => /* wgsl */ `
var<workgroup> tmp: array<vec4<f32>, ${WG}>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>,
    @builtin(local_invocation_index) l: u32, @builtin(workgroup_id) wg: vec3<u32>) {
  tmp[l] = ${perParticle}(g.x);
  workgroupBarrier();
  for (var s = ${WG / 2}u; s > 0u; s = s / 2u) {
    if (l < s) { tmp[l] = max(tmp[l], tmp[l + s]); }
    workgroupBarrier();
  }
  if (l == 0u) { partials[wg.x] = tmp[0]; }
}`;

/// WGSL statements for an entry point of WG_REDUCE threads (local index `l`): the largest of the `groups`
/// entries of `partials` into tmp[0] (needs `var<workgroup> tmp: array<vec4<f32>, WG_REDUCE>`).
export const reducePartials = (groups) => /* wgsl */ `
  var v = vec4<f32>(0.0);
  for (var k = l; k < ${groups}u; k = k + ${WG_REDUCE}u) { v = max(v, partials[k]); }
  tmp[l] = v;
  workgroupBarrier();
  for (var s = ${WG_REDUCE / 2}u; s > 0u; s = s / 2u) {
    if (l < s) { tmp[l] = max(tmp[l], tmp[l + s]); }
    workgroupBarrier();
  }`;

/// WGSL `fn decide(r)`: the step's decision from the reduced maxima r = (|v|^2, |a|^2, compression, a
/// non-finite acceleration): a failure code, or dt from the force condition and the CFL condition
/// cfl h / max(signalSpeed + v_max, pressureSpeed) (WGSL expressions: signalSpeed c0 for WCSPH, 0 for PBF
/// and DFSPH; pressureSpeed sqrt(|g| H) for DFSPH, pressure_solver.h), at most `limit` (a WGSL expression, s),
/// logged (needs `state` and `dtLog`); `accepted`: WGSL statements run for a step that goes ahead, with
/// `dtFree` the step before the limit.
export const stepDecision = (signalSpeed, { pressureSpeed = '0.0', limit = '', accepted = '' } = {}) => /* wgsl */ `
fn decide(r: vec4<f32>) {
  if (state.code != 0u) { return; }
  // A particle left the domain in the last step (undone by the undo pass): stop here.
  if (state.escaped != 0u) {
    state.code = ${FAILURE.escaped}u;
    if (state.steps > 0u) { state.steps = state.steps - 1u; }
    return;
  }
  let vmax = sqrt(r.x);
  let amax = sqrt(r.y);
  let h = P.upper.w;
  var dt = P.step.z;
  if (amax > 0.0) { dt = min(dt, 0.25 * sqrt(h / amax)); }
  // The viscous diffusion condition of laminar viscosity: dt <= 0.125 h^2 / nu.
  if (P.misc.w == ${VISCOSITY.laminar}u && P.density.z > 0.0) { dt = min(dt, 0.125 * h * h / P.density.z); }
  let speed = max(${signalSpeed} + vmax, ${pressureSpeed});
  if (speed > 0.0) { dt = min(dt, P.step.x * h / speed); }
  let dtFree = dt;
  ${limit ? `dt = min(dt, ${limit});` : ''}
  state.vmax = vmax;
  state.amax = amax;
  state.errmax = r.z;
  state.dt = dt;
  if (r.z > P.step.w) { state.code = ${FAILURE.density}u; return; }
  if (r.w > 0.0) { state.code = ${FAILURE.acceleration}u; return; }
  if (dt < P.step.y) { state.code = ${FAILURE.dt}u; return; }
  dtLog[min(state.steps, ${MAX_BATCH - 1}u)] = dt;
  state.steps = state.steps + 1u;
  ${accepted}
}`;

/// WGSL `fn summationDensity(xi)`: (rho, neighbour count without the particle itself) at xi by kernel
/// summation over the fluid (m W) and the walls (rho0 V_b W); needs `pos`, `bpos` and `cellStart`.
export const summationDensity = (fluidBase, wallBase) => /* wgsl */ `
fn summationDensity(xi: vec3<f32>) -> vec2<f32> {
  let H2 = P.lower.w * P.lower.w;
  var fs = 0.0;
  var bs = 0.0;
  var k = 0u;
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2) { fs += kernelW(sqrt(r2)); k++; }`)}
  ${neighbourLoop('xi', wallBase, `
    let q = bpos[j];
    let d = xi - q.xyz;
    let r2 = dot(d, d);
    if (r2 < H2) { bs += q.w * kernelW(sqrt(r2)); k++; }`)}
  return vec2<f32>(P.gravity.w * fs + P.eos.x * bs, f32(k) - 1.0);
}`;

/// WGSL `fn pointerAccel(xi, vi)`: the pointer force (rivulet::make_pointer_force): the velocity taken on at
/// the follow rate and a radial push, falling smoothly to zero at the radius.
export const pointerForce = /* wgsl */ `
fn pointerAccel(xi: vec3<f32>, vi: vec3<f32>) -> vec3<f32> {
  let R = P.pointer.w;
  if (R <= 0.0) { return vec3<f32>(0.0); }
  let d = xi - P.pointer.xyz;
  let r2 = dot(d, d);
  if (r2 >= R * R) { return vec3<f32>(0.0); }
  let r = sqrt(r2);
  let fall = (1.0 - r / R) * (1.0 - r / R);
  var dir = vec3<f32>(0.0);
  if (r > 1e-12) { dir = d / r; }
  return fall * (P.pointerVel.w * dir + P.visc.w * (P.pointerVel.xyz - vi));
}`;

/// The WCSPH passes of one step. `b`: params, pos, vel (w: density), acc, rhoP, count, cellStart, bpos
/// (w: volume), bmodel (rest part, gain, offset), bterm, rate, partials (one per WG particles), state, dtLog.
export class WcsphPasses {
  constructor(device, dim, b, n, nb, cells) {
    const pre = prelude(dim);
    const fluidBase = '0u', wallBase = 'P.gridDims.w + 1u';
    // Fluid densities (threads 0..n-1) and the walls' own (threads n..n+nb-1) in one dispatch: both read
    // only the positions.
    const density = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> cellStart: array<u32>;
@group(0) @binding(3) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> rhoP: array<vec2<f32>>;
@group(0) @binding(5) var<storage, read_write> count: array<f32>;
@group(0) @binding(6) var<storage, read> bmodel: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> bterm: array<f32>;
@group(0) @binding(8) var<storage, read_write> vel: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let H2 = P.lower.w * P.lower.w;
  let rho0 = P.eos.x;
  if (g.x >= P.counts.x) {
    let b = g.x - P.counts.x;
    if (b >= P.counts.y) { return; }
    let xb = bpos[b].xyz;
    var s = 0.0;
    ${neighbourLoop('xb', fluidBase, `
      let d = xb - pos[j].xyz;
      let r2 = dot(d, d);
      if (r2 < H2) { s += kernelW(sqrt(r2)); }`)}
    let model = bmodel[b];
    let rho = rho0 + model.y * (P.gravity.w * s - model.x) + model.z;
    var p = 0.0;
    if (rho > rho0) { p = max(0.0, eosPressure(rho)); }
    var term = 0.0;
    if (p > 0.0) { term = model.y * p / (rho * rho); }
    bterm[b] = term;
    return;
  }
  let i = g.x;
  let sums = summationDensity(pos[i].xyz);
  var rho = sums.x;
  let v = vel[i];
  if (P.density.x > 0.0) { rho = v.w; } else { vel[i] = vec4<f32>(v.xyz, rho); }
  rhoP[i] = vec2<f32>(rho, eosPressure(rho));
  count[i] = sums.y;
}
${summationDensity(fluidBase, wallBase)}`, 'main', 'wcsph.density');
    const forces = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> cellStart: array<u32>;
@group(0) @binding(5) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> bterm: array<f32>;
@group(0) @binding(7) var<storage, read_write> acc: array<vec4<f32>>;
@group(0) @binding(8) var<storage, read_write> partials: array<vec4<f32>>;
${pointerForce}
// Per workgroup: the largest |v|^2, |a|^2 and compression, and whether an acceleration is not finite.
${maxPerWorkgroup('forceOf')}

fn forceOf(i: u32) -> vec4<f32> {
  if (i >= P.counts.x) { return vec4<f32>(0.0); }
  let xi = pos[i].xyz;
  let vi = vel[i].xyz;
  let ri = rhoP[i];
  let termI = ri.y / (ri.x * ri.x);
  let H2 = P.lower.w * P.lower.w;
  let h = P.upper.w;
  let m = P.gravity.w;
  let rho0 = P.eos.x;
  // Surface tension's acceleration, when on, is already in acc (surface_tension.js).
  var a = select(vec3<f32>(0.0), acc[i].xyz, P.density.w > 0.0);
  ${neighbourLoop('xi', fluidBase, `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) {
      let F = kernelF(sqrt(r2));
      let rj = rhoP[j];
      // Monaghan (1992) symmetric pressure force.
      a += d * (-m * F * (termI + rj.y / (rj.x * rj.x))) + fluidViscosity(d, vi - vel[j].xyz, r2, F, ri.x, rj.x);
    }`)}
  ${neighbourLoop('xi', wallBase, `
    let q = bpos[j];
    let d = xi - q.xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) {
      let F = kernelF(sqrt(r2));
      a += d * (-rho0 * q.w * F * (termI + bterm[j])) + wallViscosity(d, vi, r2, F, q.w, ri.x);
    }`)}
  a += P.gravity.xyz + pointerAccel(xi, vi);
  acc[i] = vec4<f32>(a, 0.0);
  return stepMaxima(a, vi, ri.x);
}`, 'main', 'wcsph.forces');
    const groups = Math.ceil(n / WG);
    const finish = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read> partials: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> state: State;
@group(0) @binding(3) var<storage, read_write> dtLog: array<f32>;
var<workgroup> tmp: array<vec4<f32>, ${WG_REDUCE}>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(local_invocation_index) l: u32) {
${reducePartials(groups)}
  if (l == 0u) { decide(tmp[0]); }
}
${stepDecision('P.eos.y')}
`, 'main', 'wcsph.finish');
    // With x_ij = x_i - x_j and grad_i W_ij = x_ij F_ij (density_diffusion_fourtakas2019.h):
    //   D_i = 2 delta h c0 (m / rho0) sum_j (rho_j - rho_i - rho^H_ij) (x_ji . grad_i W_ij) / (r^2 + 0.01 h^2),
    //   rho^H_ij = rho0 g . (x_j - x_i) / c0^2; fluid pairs only, the neighbour volume m / rho0.
    const rate = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> acc: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> cellStart: array<u32>;
@group(0) @binding(5) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> state: State;
@group(0) @binding(7) var<storage, read_write> rate: array<f32>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x || state.code != 0u || P.density.x <= 0.0) { return; }
  let dt = state.dt;
  let xi = pos[i].xyz;
  let ui = vel[i].xyz + acc[i].xyz * dt;  // the integrate pass's drift velocity
  let rhoI = vel[i].w;
  let H2 = P.lower.w * P.lower.w;
  let h = P.upper.w;
  let m = P.gravity.w;
  let rho0 = P.eos.x;
  let c0 = P.eos.y;
  // g . x_ij rho0 / c0^2 = -rho^H_ij.
  let head = P.gravity.xyz * (rho0 / (c0 * c0));
  let eta2 = 0.01 * h * h;
  var fluid = 0.0;
  var diffuse = 0.0;
  var wall = 0.0;
  ${neighbourLoop('xi', fluidBase, `
    let q = pos[j];
    let d = xi - q.xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) {
      let F = kernelF(sqrt(r2));
      let vj = vel[j];
      fluid += dot(ui - (vj.xyz + acc[j].xyz * dt), d) * F;
      // x_ji . x_ij F = -r^2 F.
      diffuse += (vj.w - rhoI + dot(head, d)) * (-r2 * F) / (r2 + eta2);
    }`)}
  ${neighbourLoop('xi', wallBase, `
    let q = bpos[j];
    let d = xi - q.xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) { wall += dot(ui, d) * kernelF(sqrt(r2)) * q.w; }`)}
  rate[i] = m * fluid + rho0 * wall + 2.0 * P.density.x * h * c0 * (m / rho0) * diffuse;
}`, 'main', 'wcsph.rate');
    const integrate = pipeline(device, `${pre}
${stateStruct(true)}
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> acc: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read_write> state: State;
@group(0) @binding(5) var<storage, read> rate: array<f32>;
@group(0) @binding(6) var<storage, read_write> rhoP: array<vec2<f32>>;
@group(0) @binding(7) var<storage, read> xsphDv: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x || state.code != 0u) { return; }
  let dt = state.dt;
  let v = vel[i].xyz + acc[i].xyz * dt;
  // XSPH moves the particle with v + dv, its velocity stays v (xsph.js).
  let x = pos[i].xyz + (v + select(vec3<f32>(0.0), xsphDv[i].xyz, P.pbf.w > 0.0)) * dt;
  var rho = vel[i].w;
  if (P.density.x > 0.0) {
    // The density's counterpart of the drift, with the state of the new time for the frame.
    rho += dt * rate[i];
    rhoP[i] = vec2<f32>(rho, eosPressure(rho));
  }
  vel[i] = vec4<f32>(v, rho);
  pos[i] = vec4<f32>(x, pos[i].w);
  if (!insideEscapeBox(x)) { atomicStore(&state.escaped, 1u); }
}`, 'main', 'wcsph.integrate');
    const undo = pipeline(device, `${pre}
${stateStruct(false)}
@group(0) @binding(1) var<storage, read_write> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> acc: array<vec4<f32>>;
@group(0) @binding(4) var<storage, read> state: State;
@group(0) @binding(5) var<storage, read> rate: array<f32>;
@group(0) @binding(6) var<storage, read_write> rhoP: array<vec2<f32>>;
@group(0) @binding(7) var<storage, read> xsphDv: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x || state.escaped == 0u || state.code != 0u) { return; }
  let dt = state.dt;
  let v = vel[i].xyz;
  var rho = vel[i].w;
  if (P.density.x > 0.0) {
    rho -= dt * rate[i];
    rhoP[i] = vec2<f32>(rho, eosPressure(rho));
  }
  pos[i] = vec4<f32>(pos[i].xyz - (v + select(vec3<f32>(0.0), xsphDv[i].xyz, P.pbf.w > 0.0)) * dt, pos[i].w);
  vel[i] = vec4<f32>(v - acc[i].xyz * dt, rho);
}`, 'main', 'wcsph.undo');
    const per = Math.ceil(n / WG);
    /// The step with continuity density (delta > 0).
    this.continuity = [
      [density, [b.params, b.pos, b.cellStart, b.bpos, b.rhoP, b.count, b.bmodel, b.bterm, b.vel], Math.ceil((n + nb) / WG)],
      [forces, [b.params, b.pos, b.vel, b.rhoP, b.cellStart, b.bpos, b.bterm, b.acc, b.partials], per],
      [finish, [b.params, b.partials, b.state, b.dtLog], 1],
      [rate, [b.params, b.pos, b.vel, b.acc, b.cellStart, b.bpos, b.state, b.rate], per],
      [integrate, [b.params, b.pos, b.vel, b.acc, b.state, b.rate, b.rhoP, b.xsphDv], per],
      [undo, [b.params, b.pos, b.vel, b.acc, b.state, b.rate, b.rhoP, b.xsphDv], per],
    ].map(([pipe, bufs, count]) => ({ pipe, group: bindGroup(device, pipe, bufs), count }));
    /// The step with summation density (delta = 0): no rate pass.
    this.summation = this.continuity.filter((_, k) => k !== 3);
    /// The density pass alone, for the initial state's densities and pressures.
    this.densityOnly = this.continuity.slice(0, 1);
  }

  /// Records one step's passes (after the grid build) into `encoder`; `continuity`: delta > 0; `afterDensity`: the
  /// passes to run after the density pass (surface tension, XSPH; an object with encode(encoder)), or null.
  encode(encoder, continuity, afterDensity = null, passes = continuity ? this.continuity : this.summation) {
    encodeDispatches(encoder, passes.slice(0, 1), 'count');
    afterDensity?.encode(encoder);
    encodeDispatches(encoder, passes.slice(1), 'count');
  }
}
