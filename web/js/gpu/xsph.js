// XSPH velocity smoothing of Monaghan (1989), as the core's viscosity/xsph_monaghan1989.h applies it with
// WCSPH and DFSPH: each particle moves with v_i + dv_i, dv_i = eps sum_j (2 m / (rho_i + rho_j)) (v_j - v_i) W_ij
// from the step's starting velocities, while its velocity stays v_i (World::kick_drift). PBF smooths its
// velocities in its own step instead (pbf.js). The pass runs after the solver's density pass; the solver's
// integrate pass adds dv to the drift where eps = P.pbf.w > 0.
//
//     const x = new XsphPass(device, dim, buffers, n);
//     x.encode(encoder);   // after the density pass; buffers.xsphDv then holds dv
import { WG, prelude, encodeDispatches, neighbourLoop, pipeline, bindGroup } from './common.js';

/// The pass. `b`: params, pos, vel, rhoP, cellStart, xsphDv (dv, read by the integrate passes).
export class XsphPass {
  constructor(device, dim, b, n) {
    const pipe = pipeline(device, `${prelude(dim)}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(4) var<storage, read> cellStart: array<u32>;
@group(0) @binding(5) var<storage, read_write> dv: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let H2 = P.lower.w * P.lower.w;
  let xi = pos[i].xyz;
  let vi = vel[i].xyz;
  let rhoI = rhoP[i].x;
  var s = vec3<f32>(0.0);
  ${neighbourLoop('xi', '0u', `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H2 && r2 > 0.0) { s += (vel[j].xyz - vi) * (2.0 * P.gravity.w * kernelW(sqrt(r2)) / (rhoI + rhoP[j].x)); }`)}
  dv[i] = vec4<f32>(s * P.pbf.w, 0.0);
}`, 'main', 'xsph');
    this.passes = [{ pipe, group: bindGroup(device, pipe, [b.params, b.pos, b.vel, b.rhoP, b.cellStart, b.xsphDv]), count: Math.ceil(n / WG) }];
  }

  /// Records the pass into `encoder`.
  encode(encoder) {
    encodeDispatches(encoder, this.passes, 'count');
  }
}
