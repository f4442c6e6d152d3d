// Surface tension of Akinci, Akinci & Teschner (2013), "Versatile surface tension and adhesion for SPH
// fluids", ACM TOG 32(6), as the core's forces/surface_tension_akinci2013.cpp, for every solver on the GPU:
//   normals   n_i = H sum_j (m / rho_j) grad W_ij
//   force     acc_i = -gamma sum_j K_ij [ m C(|x_ij|) x_ij / |x_ij| + (n_i - n_j) ],  K_ij = 2 rho0 / (rho_i + rho_j)
// with the cohesion kernel C (2D: 12.834 / H^8, 3D: 32 / (pi H^9), times the same polynomial). The force pass
// writes acc, which the solver's forces pass then adds its accelerations to (P.density.w = gamma > 0).
// Both passes run after the solver's density pass.
//
//     const st = new SurfaceTensionPasses(device, dim, buffers, n);
//     st.encode(encoder);   // between the solver's density and forces passes
import { WG, prelude, encodeDispatches, neighbourLoop, pipeline, bindGroup } from './common.js';

/// The two passes. `b`: params, pos, rhoP, cellStart, acc; the normals buffer is made here.
export class SurfaceTensionPasses {
  constructor(device, dim, b, n) {
    const pre = prelude(dim);
    const groups = Math.ceil(n / WG);
    this.normals = device.createBuffer({ size: Math.max(16, n * 16), usage: GPUBufferUsage.STORAGE, label: 'surfaceTension.normals' });
    const normals = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> cellStart: array<u32>;
@group(0) @binding(4) var<storage, read_write> normals: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let H = P.lower.w;
  let xi = pos[i].xyz;
  var s = vec3<f32>(0.0);
  ${neighbourLoop('xi', '0u', `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H * H && r2 > 0.0) { s += d * (kernelF(sqrt(r2)) * P.gravity.w / rhoP[j].x); }`)}
  normals[i] = vec4<f32>(s * H, 0.0);
}`, 'main', 'surfaceTension.normals');
    const sigma = dim === 3 ? `32.0 / (3.14159265358979 * H6 * H3)` : `12.834 / (H6 * H * H)`;
    const force = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> rhoP: array<vec2<f32>>;
@group(0) @binding(3) var<storage, read> cellStart: array<u32>;
@group(0) @binding(4) var<storage, read> normals: array<vec4<f32>>;
@group(0) @binding(5) var<storage, read_write> acc: array<vec4<f32>>;

// C(r) (1/m^3 in 3D, 1/m^2 in 2D; cohesion_kernel_akinci2013).
fn cohesion(r: f32) -> f32 {
  let H = P.lower.w;
  if (r <= 0.0 || r > H) { return 0.0; }
  let H3 = H * H * H;
  let H6 = H3 * H3;
  let sigma = ${sigma};
  let t = (H - r) * r;
  let t3 = t * t * t;
  if (2.0 * r > H) { return sigma * t3; }
  return sigma * (2.0 * t3 - H6 / 64.0);
}

@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let H = P.lower.w;
  let m = P.gravity.w;
  let rho0 = P.eos.x;
  let xi = pos[i].xyz;
  let ni = normals[i].xyz;
  let rhoI = rhoP[i].x;
  var s = vec3<f32>(0.0);
  ${neighbourLoop('xi', '0u', `
    let d = xi - pos[j].xyz;
    let r2 = dot(d, d);
    if (r2 < H * H && r2 > 0.0) {
      let r = sqrt(r2);
      let K = 2.0 * rho0 / (rhoI + rhoP[j].x);
      s += (d * (m * cohesion(r) / r) + (ni - normals[j].xyz)) * K;
    }`)}
  acc[i] = vec4<f32>(s * -P.density.w, 0.0);
}`, 'main', 'surfaceTension.force');
    const make = (pipe, bufs) => ({ pipe, group: bindGroup(device, pipe, bufs), count: groups });
    this.passes = [
      make(normals, [b.params, b.pos, b.rhoP, b.cellStart, this.normals]),
      make(force, [b.params, b.pos, b.rhoP, b.cellStart, this.normals, b.acc]),
    ];
  }

  /// Records both passes into `encoder`.
  encode(encoder) {
    encodeDispatches(encoder, this.passes, 'count');
  }

  /// Frees the normals.
  destroy() {
    this.normals.destroy();
  }
}
