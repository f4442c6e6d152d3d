// Whole-fluid diagnostics and the frame for drawing, made on the GPU once per batch:
//   stats  sum of m |v|^2 / 2 (kinetic energy), of -m g.x (potential energy, zero at the origin), of the
//          compression max(0, rho / rho0 - 1), its maximum and the largest |v|, as rivulet::Stats has them
//          (f32 sums per workgroup, then over the workgroups)
//   pack   positions, D floats per particle, then the displayed field, one float per particle, into one
//          buffer that the frame's readback copies at once
//
//     const s = new StatsPasses(device, dim, buffers, n);
//     s.encode(encoder);     // after the batch's steps: buffers.stats, buffers.packed
import { WG, WG_REDUCE, prelude, encodeDispatches, neighbourLoop, pipeline, bindGroup } from './common.js';

/// Displayed fields the GPU computes, by rivulet::Field number; for the others it packs the pressure (the
/// worker turns it into the dynamic pressure, Field 5, with the core's rule).
export const GPU_FIELDS = new Set([0, 1, 2, 3, 4]);

/// The stats and pack passes. `b`: params, pos, vel, rhoP, count, cellStart, bpos, statPartials, stats, packed.
export class StatsPasses {
  constructor(device, dim, b, n) {
    const pre = prelude(dim);
    const groups = Math.ceil(n / WG_REDUCE);
    const reduce = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read_write> partials: array<vec4<f32>>;
var<workgroup> sums: array<vec4<f32>, ${WG_REDUCE}>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(global_invocation_id) g: vec3<u32>,
    @builtin(local_invocation_index) l: u32, @builtin(workgroup_id) w: vec3<u32>) {
  let i = g.x;
  var s = vec4<f32>(0.0);
  var mx = vec4<f32>(0.0);
  if (i < P.counts.x) {
    let m = P.gravity.w;
    let v = vel[i].xyz;
    let err = max(0.0, rhoP[i].x / P.eos.x - 1.0);
    s = vec4<f32>(0.5 * m * dot(v, v), -m * dot(P.gravity.xyz, pos[i].xyz), err, 0.0);
    mx = vec4<f32>(err, dot(v, v), 0.0, 0.0);
  }
  sums[l] = s;
  workgroupBarrier();
  for (var k = ${WG_REDUCE / 2}u; k > 0u; k = k / 2u) {
    if (l < k) { sums[l] = sums[l] + sums[l + k]; }
    workgroupBarrier();
  }
  let total = sums[0];
  workgroupBarrier();
  sums[l] = mx;
  workgroupBarrier();
  for (var k = ${WG_REDUCE / 2}u; k > 0u; k = k / 2u) {
    if (l < k) { sums[l] = max(sums[l], sums[l + k]); }
    workgroupBarrier();
  }
  if (l == 0u) {
    partials[2u * w.x] = total;
    partials[2u * w.x + 1u] = sums[0];
  }
}`, 'main', 'stats.reduce');
    const finish = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> partials: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> stats: array<vec4<f32>>;
@compute @workgroup_size(1) fn main() {
  var s = vec4<f32>(0.0);
  var mx = vec4<f32>(0.0);
  for (var k = 0u; k < ${groups}u; k++) {
    s = s + partials[2u * k];
    mx = max(mx, partials[2u * k + 1u]);
  }
  // kinetic, potential, mean compression, largest compression; largest speed
  stats[0] = vec4<f32>(s.x, s.y, s.z / f32(max(P.counts.x, 1u)), mx.x);
  stats[1] = vec4<f32>(sqrt(mx.y), 0.0, 0.0, 0.0);
}`, 'main', 'stats.finish');
    const pack = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> count: array<f32>;
@group(0) @binding(5) var<storage, read> cellStart: array<u32>;
@group(0) @binding(6) var<storage, read> bpos: array<vec4<f32>>;
@group(0) @binding(7) var<storage, read_write> packed: array<f32>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  let n = P.counts.x;
  if (i >= n) { return; }
  let x = pos[i];
  for (var d = 0u; d < DIM; d++) { packed[i * DIM + d] = x[d]; }
  let field = P.misc.x;
  var f = rhoP[i].y;
  if (field == 0u) { f = rhoP[i].x; }
  else if (field == 2u) { f = length(vel[i].xyz); }
  else if (field == 4u) { f = count[i]; }
  else if (field == 3u) {
    // div v_i = (1/rho_i) sum_j m (v_j - v_i) . grad W_ij, walls at rest (World::compute_field).
    let xi = x.xyz;
    let vi = vel[i].xyz;
    let H2 = P.lower.w * P.lower.w;
    var s = 0.0;
    ${neighbourLoop('xi', '0u', `
      let d = xi - pos[j].xyz;
      let r2 = dot(d, d);
      if (r2 < H2 && r2 > 0.0) { s += P.gravity.w * dot(vel[j].xyz - vi, d) * kernelF(sqrt(r2)); }`)}
    ${neighbourLoop('xi', 'P.gridDims.w + 1u', `
      let q = bpos[j];
      let d = xi - q.xyz;
      let r2 = dot(d, d);
      if (r2 < H2 && r2 > 0.0) { s -= P.eos.x * q.w * dot(vi, d) * kernelF(sqrt(r2)); }`)}
    f = s / rhoP[i].x;
  }
  packed[n * DIM + i] = f;
}`, 'main', 'stats.pack');
    this.passes = [
      [reduce, [b.params, b.pos, b.vel, b.rhoP, b.statPartials], groups],
      [finish, [b.params, b.statPartials, b.stats], 1],
      [pack, [b.params, b.pos, b.vel, b.rhoP, b.count, b.cellStart, b.bpos, b.packed], Math.ceil(n / WG)],
    ].map(([pipe, bufs, count]) => ({ pipe, group: bindGroup(device, pipe, bufs), count }));
  }

  /// Records the stats and pack passes into `encoder`.
  encode(encoder) {
    encodeDispatches(encoder, this.passes, 'count');
  }
}
