// WebGL2 renderer: particles as round point sprites (2D), a kernel-splatted continuous field (2D), shaded
// sphere impostors with an orbit camera (3D), and a liquid surface (2D: the thresholded kernel sum; 3D:
// screen-space fluid rendering; docs/web.md, Views). Colours come from a 256x1 colour-map texture indexed by the
// particle field normalised to the current range, so a frame costs two buffer uploads and a few draw calls.
import { colormapTable, defaultColormap } from './colormaps.js';

const VS_POINTS_2D = `#version 300 es
layout(location = 0) in vec2 a_pos;
layout(location = 1) in float a_val;
uniform vec4 u_xform;   // clip = pos * xy + zw
uniform float u_size;   // point diameter (px)
uniform vec2 u_range;   // field range mapped to [0, 1]
out float v_t;
void main() {
  gl_Position = vec4(a_pos * u_xform.xy + u_xform.zw, 0.0, 1.0);
  gl_PointSize = u_size;
  v_t = (a_val - u_range.x) / (u_range.y - u_range.x);
}`;

const FS_POINTS = `#version 300 es
precision highp float;
uniform sampler2D u_cmap;
uniform vec4 u_solid;   // alpha > 0: draw in this colour instead of the colour map
in float v_t;
out vec4 o_color;
void main() {
  vec2 d = gl_PointCoord * 2.0 - 1.0;
  float r2 = dot(d, d);
  if (r2 > 1.0) discard;
  vec3 c = u_solid.a > 0.0 ? u_solid.rgb : texture(u_cmap, vec2(clamp(v_t, 0.0, 1.0) * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
  o_color = vec4(c, 1.0);
}`;

// Continuous field, pass 1: every particle adds V W(r, h) (t, 1) to a float target (Shepard interpolation:
// the field is sum V W t / sum V W; sum V W ~ 1 inside the liquid and falls to ~0.5 at a free surface).
const FS_SPLAT = `#version 300 es
precision highp float;
uniform float u_H;        // kernel support radius (m)
uniform float u_volume;   // particle volume, spacing^2 (m^2)
in float v_t;
out vec4 o_sum;
void main() {
  vec2 d = gl_PointCoord * 2.0 - 1.0;
  float h = 0.5 * u_H;
  float q = length(d) * 2.0;  // r / h with r = |d| H
  if (q >= 2.0) discard;
  float w = q < 1.0 ? 1.0 - 1.5 * q * q + 0.75 * q * q * q : 0.25 * (2.0 - q) * (2.0 - q) * (2.0 - q);
  w *= 10.0 / (7.0 * 3.14159265 * h * h);   // cubic spline, 2D normalisation (Monaghan 1992)
  float vw = u_volume * w;
  o_sum = vec4(vw * clamp(v_t, 0.0, 1.0), vw, 0.0, 0.0);
}`;

const VS_QUAD = `#version 300 es
out vec2 v_uv;
void main() {
  vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
  v_uv = p;
  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}`;

const FS_RESOLVE = `#version 300 es
precision highp float;
uniform sampler2D u_sum;
uniform sampler2D u_cmap;
in vec2 v_uv;
out vec4 o_color;
void main() {
  vec4 s = texture(u_sum, v_uv);
  if (s.g < 0.25) discard;
  float t = s.r / s.g;
  vec3 c = texture(u_cmap, vec2(clamp(t, 0.0, 1.0) * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
  o_color = vec4(c, smoothstep(0.25, 0.45, s.g));
}`;

const VS_SPHERES = `#version 300 es
layout(location = 0) in vec3 a_pos;
layout(location = 1) in float a_val;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_radius;     // sphere radius (m)
uniform float u_viewportH;  // drawing-buffer height (px)
uniform vec2 u_range;
out float v_t;
out vec3 v_center;
void main() {
  vec4 vp = u_view * vec4(a_pos, 1.0);
  v_center = vp.xyz;
  gl_Position = u_proj * vp;
  gl_PointSize = max(1.0, u_viewportH * u_proj[1][1] * u_radius / gl_Position.w);
  v_t = (a_val - u_range.x) / (u_range.y - u_range.x);
}`;

const FS_SPHERES = `#version 300 es
precision highp float;
uniform sampler2D u_cmap;
uniform mat4 u_proj;
uniform float u_radius;
uniform vec4 u_solid;
in float v_t;
in vec3 v_center;
out vec4 o_color;
void main() {
  vec2 d = gl_PointCoord * 2.0 - 1.0;
  d.y = -d.y;
  float r2 = dot(d, d);
  if (r2 > 1.0) discard;
  vec3 n = vec3(d, sqrt(1.0 - r2));
  vec3 p = v_center + n * u_radius;
  vec4 clip = u_proj * vec4(p, 1.0);
  gl_FragDepth = clip.z / clip.w * 0.5 + 0.5;
  vec3 base = u_solid.a > 0.0 ? u_solid.rgb : texture(u_cmap, vec2(clamp(v_t, 0.0, 1.0) * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
  vec3 l = normalize(vec3(0.35, 0.6, 1.0));
  float diffuse = max(dot(n, l), 0.0);
  float spec = pow(max(dot(reflect(-l, n), vec3(0.0, 0.0, 1.0)), 0.0), 40.0);
  o_color = vec4(base * (0.3 + 0.7 * diffuse) + vec3(0.35 * spec), 1.0);
}`;

// Liquid view, 2D: the splatted sum V W (FS_SPLAT) thresholded at u_level of its rest value (1) is the liquid;
// inside, the Shepard-normalised field is colour-mapped; a darker line of u_outline pixels marks the level
// set. The signed distance to the level set comes from the sum's screen-space gradient.
const FS_LIQUID_2D = `#version 300 es
precision highp float;
uniform sampler2D u_sum;
uniform sampler2D u_cmap;
uniform float u_level;
uniform float u_outline;  // outline width (px)
in vec2 v_uv;
out vec4 o_color;
void main() {
  vec4 s = texture(u_sum, v_uv);
  float g = s.g;
  vec2 grad = vec2(dFdx(g), dFdy(g));
  float dist = (g - u_level) / max(length(grad), 1e-5);   // px inside the surface (negative: outside)
  if (dist < -1.0) discard;
  float t = s.r / max(s.g, 1e-6);
  vec3 c = texture(u_cmap, vec2(clamp(t, 0.0, 1.0) * (255.0 / 256.0) + 0.5 / 256.0, 0.5)).rgb;
  c = mix(c * 0.35, c, smoothstep(u_outline - 0.5, u_outline + 0.5, dist));
  o_color = vec4(c, clamp(dist + 1.0, 0.0, 1.0));
}`;

// Liquid view, 3D (screen-space fluid rendering, van der Laan, Green & Sainz 2009). Pass 1: each particle
// as a sphere splat writes its eye-space depth (m, > 0; 0 is empty) and the hardware depth, so the nearest
// surface wins and obstacles in front hide the liquid.
const FS_LIQUID_DEPTH = `#version 300 es
precision highp float;
uniform mat4 u_proj;
uniform float u_radius;
in float v_t;
in vec3 v_center;
out vec4 o_depth;
void main() {
  vec2 d = gl_PointCoord * 2.0 - 1.0;
  d.y = -d.y;
  float r2 = dot(d, d);
  if (r2 > 1.0) discard;
  vec3 p = v_center + vec3(d, sqrt(1.0 - r2)) * u_radius;
  vec4 clip = u_proj * vec4(p, 1.0);
  gl_FragDepth = clip.z / clip.w * 0.5 + 0.5;
  o_depth = vec4(-p.z, 0.0, 0.0, 1.0);
}`;

// Pass 2: thickness (m), summed additively: every particle spreads its volume over the screen with the 2D
// cubic spline of support u_radius, so the sum is smooth and its integral is the liquid's volume.
const FS_LIQUID_THICKNESS = `#version 300 es
precision highp float;
uniform float u_radius;
uniform float u_volume;   // particle volume, spacing^3 (m^3)
in float v_t;
in vec3 v_center;
out vec4 o_thick;
void main() {
  vec2 d = gl_PointCoord * 2.0 - 1.0;
  float q = length(d) * 2.0;
  if (q >= 2.0) discard;
  float h = 0.5 * u_radius;
  float w = q < 1.0 ? 1.0 - 1.5 * q * q + 0.75 * q * q * q : 0.25 * (2.0 - q) * (2.0 - q) * (2.0 - q);
  o_thick = vec4(u_volume * w * 10.0 / (7.0 * 3.14159265 * h * h), 0.0, 0.0, 0.0);
}`;

// Pass 3, run horizontally and vertically (twice): the narrow-range filter of Truong & Yuksel (2018), a 1D
// Gaussian over the depth whose samples are kept within u_mu of the centre's depth: samples farther behind
// (another layer) are left out, samples in front are clamped to the range, so silhouettes stay sharp while
// the bumps of the spheres are smoothed away. The radius is u_worldRadius projected at the centre's depth.
const FS_LIQUID_FILTER = `#version 300 es
precision highp float;
uniform sampler2D u_depth;
uniform ivec2 u_dir;
uniform float u_worldRadius;  // filter radius (m)
uniform float u_pxPerMetre;   // pixels per metre at unit depth
uniform float u_mu;           // depth range kept around the centre (m)
out vec4 o_depth;
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  ivec2 hi = textureSize(u_depth, 0) - 1;
  float z0 = texelFetch(u_depth, px, 0).r;
  if (z0 <= 0.0) { o_depth = vec4(0.0); return; }
  float r = min(16.0, u_worldRadius * u_pxPerMetre / z0);
  int n = int(ceil(r));
  float inv2s2 = 1.0 / (2.0 * max(0.25 * r * r, 0.25));
  float sum = 0.0, wsum = 0.0;
  for (int i = -n; i <= n; ++i) {
    float z = texelFetch(u_depth, clamp(px + u_dir * i, ivec2(0), hi), 0).r;
    if (z <= 0.0 || z > z0 + u_mu) continue;
    z = max(z, z0 - u_mu);
    float w = exp(-float(i * i) * inv2s2);
    sum += w * z;
    wsum += w;
  }
  o_depth = vec4(sum / wsum, 0.0, 0.0, 1.0);
}`;

// Pass 4: normals from the smoothed depth (the smaller of the one-sided differences, so edges do not bend),
// Schlick's Fresnel between the reflected sky gradient and the refracted background (offset along the normal,
// attenuated by Beer-Lambert absorption over the thickness, plus the light the liquid scatters back), and a
// highlight. Writes the liquid's depth so the tank's wire frame is hidden behind it.
const FS_LIQUID_SHADE = `#version 300 es
precision highp float;
uniform sampler2D u_scene;
uniform sampler2D u_depth;
uniform sampler2D u_thick;
uniform mat4 u_proj;
uniform mat3 u_camToWorld;
uniform vec3 u_absorb;     // absorption coefficients (1/m)
uniform float u_refract;   // refraction offset (uv per unit normal)
out vec4 o_color;
vec3 viewPos(vec2 px, float z, vec2 size) {
  vec2 ndc = px / size * 2.0 - 1.0;
  return vec3(ndc.x * z / u_proj[0][0], ndc.y * z / u_proj[1][1], -z);
}
vec3 sky(vec3 d) {
  float y = d.y;
  vec3 up = mix(vec3(0.78, 0.86, 0.94), vec3(0.32, 0.5, 0.78), clamp(y, 0.0, 1.0));
  vec3 down = mix(vec3(0.5, 0.52, 0.55), vec3(0.2, 0.21, 0.23), clamp(-y * 3.0, 0.0, 1.0));
  return y >= 0.0 ? up : down;
}
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  ivec2 hi = textureSize(u_depth, 0) - 1;
  vec2 size = vec2(textureSize(u_depth, 0));
  vec3 bg = texelFetch(u_scene, px, 0).rgb;
  float z0 = texelFetch(u_depth, px, 0).r;
  if (z0 <= 0.0) { o_color = vec4(bg, 1.0); gl_FragDepth = 1.0; return; }
  vec2 c = vec2(px) + 0.5;
  vec3 p = viewPos(c, z0, size);
  float zr = texelFetch(u_depth, min(px + ivec2(1, 0), hi), 0).r, zl = texelFetch(u_depth, max(px - ivec2(1, 0), 0), 0).r;
  float zu = texelFetch(u_depth, min(px + ivec2(0, 1), hi), 0).r, zd = texelFetch(u_depth, max(px - ivec2(0, 1), 0), 0).r;
  vec3 dr = zr > 0.0 ? viewPos(c + vec2(1, 0), zr, size) - p : vec3(1e9);
  vec3 dl = zl > 0.0 ? p - viewPos(c - vec2(1, 0), zl, size) : vec3(1e9);
  vec3 du = zu > 0.0 ? viewPos(c + vec2(0, 1), zu, size) - p : vec3(1e9);
  vec3 dd = zd > 0.0 ? p - viewPos(c - vec2(0, 1), zd, size) : vec3(1e9);
  vec3 ddx = abs(dr.z) < abs(dl.z) ? dr : dl;
  vec3 ddy = abs(du.z) < abs(dd.z) ? du : dd;
  vec3 n = (ddx.x > 1e8 || ddy.x > 1e8) ? vec3(0.0, 0.0, 1.0) : normalize(cross(ddx, ddy));
  vec3 v = normalize(-p);
  float th = texelFetch(u_thick, px, 0).r;
  vec3 T = exp(-u_absorb * th);
  vec2 uv = c / size + n.xy * u_refract * min(th * 8.0, 1.0);
  vec3 lv = normalize(vec3(0.35, 0.6, 1.0));
  vec3 scatter = vec3(0.16, 0.5, 0.72) * (0.45 + 0.55 * max(dot(n, lv), 0.0));
  vec3 refr = texture(u_scene, uv).rgb * T + scatter * (1.0 - T);
  vec3 refl = sky(u_camToWorld * reflect(-v, n));
  float F = 0.02 + 0.98 * pow(1.0 - max(dot(n, v), 0.0), 5.0);
  float spec = pow(max(dot(reflect(-lv, n), v), 0.0), 120.0);
  o_color = vec4(mix(refr, refl, F) + vec3(0.6 * spec), 1.0);
  vec4 clip = u_proj * vec4(p, 1.0);
  gl_FragDepth = clip.z / clip.w * 0.5 + 0.5;
}`;

// Tank floor under the 3D liquid view: a checker board of u_tile squares, for the refraction to show.
const VS_FLOOR = `#version 300 es
layout(location = 0) in vec3 a_pos;
uniform mat4 u_view;
uniform mat4 u_proj;
out vec3 v_world;
void main() {
  v_world = a_pos;
  gl_Position = u_proj * u_view * vec4(a_pos, 1.0);
}`;

const FS_FLOOR = `#version 300 es
precision highp float;
uniform float u_tile;
in vec3 v_world;
out vec4 o_color;
void main() {
  vec2 cell = floor(v_world.xz / u_tile);
  float k = mod(cell.x + cell.y, 2.0);
  o_color = vec4(mix(vec3(0.42, 0.44, 0.47), vec3(0.72, 0.73, 0.74), k), 1.0);
}`;

const VS_LINES = `#version 300 es
layout(location = 0) in vec3 a_pos;
uniform mat4 u_view;
uniform mat4 u_proj;
void main() { gl_Position = u_proj * u_view * vec4(a_pos, 1.0); }`;

const FS_LINES = `#version 300 es
precision highp float;
uniform vec4 u_color;
out vec4 o_color;
void main() { o_color = u_color; }`;

function compile(gl, type, src) {
  const s = gl.createShader(type);
  gl.shaderSource(s, src);
  gl.compileShader(s);
  if (!gl.getShaderParameter(s, gl.COMPILE_STATUS)) throw new Error(`shader: ${gl.getShaderInfoLog(s)}`);
  return s;
}

function program(gl, vs, fs) {
  const p = gl.createProgram();
  gl.attachShader(p, compile(gl, gl.VERTEX_SHADER, vs));
  gl.attachShader(p, compile(gl, gl.FRAGMENT_SHADER, fs));
  gl.linkProgram(p);
  if (!gl.getProgramParameter(p, gl.LINK_STATUS)) throw new Error(`program: ${gl.getProgramInfoLog(p)}`);
  const uniforms = {};
  const n = gl.getProgramParameter(p, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < n; ++i) {
    const name = gl.getActiveUniform(p, i).name;
    uniforms[name] = gl.getUniformLocation(p, name);
  }
  return { p, u: uniforms };
}

// Minimal column-major 4x4 matrix helpers (Float32Array(16)).
const mat4 = {
  perspective(out, fovy, aspect, near, far) {
    const f = 1 / Math.tan(fovy / 2);
    out.fill(0);
    out[0] = f / aspect;
    out[5] = f;
    out[10] = (far + near) / (near - far);
    out[11] = -1;
    out[14] = (2 * far * near) / (near - far);
    return out;
  },
  lookAt(out, eye, target, up) {
    let zx = eye[0] - target[0], zy = eye[1] - target[1], zz = eye[2] - target[2];
    let l = Math.hypot(zx, zy, zz);
    zx /= l; zy /= l; zz /= l;
    let xx = up[1] * zz - up[2] * zy, xy = up[2] * zx - up[0] * zz, xz = up[0] * zy - up[1] * zx;
    l = Math.hypot(xx, xy, xz);
    xx /= l; xy /= l; xz /= l;
    const yx = zy * xz - zz * xy, yy = zz * xx - zx * xz, yz = zx * xy - zy * xx;
    out[0] = xx; out[1] = yx; out[2] = zx; out[3] = 0;
    out[4] = xy; out[5] = yy; out[6] = zy; out[7] = 0;
    out[8] = xz; out[9] = yz; out[10] = zz; out[11] = 0;
    out[12] = -(xx * eye[0] + xy * eye[1] + xz * eye[2]);
    out[13] = -(yx * eye[0] + yy * eye[1] + yz * eye[2]);
    out[14] = -(zx * eye[0] + zy * eye[1] + zz * eye[2]);
    out[15] = 1;
    return out;
  },
};

// Liquid view tuning, in particle spacings where a length: the 2D fill level (fraction of the rest sum V W),
// the 3D splat radius, the depth filter's radius and depth range (docs/web.md, Views).
const LIQUID_LEVEL_2D = 0.5;
const LIQUID_RADIUS = 0.6;
const LIQUID_FILTER_RADIUS = 3.0;
const LIQUID_FILTER_RANGE = 3.0;

/// Draws one scene on a canvas; owns all GL objects.
export class Renderer {
  constructor(canvas) {
    this.canvas = canvas;
    const gl = canvas.getContext('webgl2', { antialias: false, alpha: false, preserveDrawingBuffer: true, depth: true });
    if (!gl) throw new Error('WebGL2 is not available in this browser');
    this.gl = gl;
    this.floatTargets = !!gl.getExtension('EXT_color_buffer_float');
    this.points2d = program(gl, VS_POINTS_2D, FS_POINTS);
    this.splat = program(gl, VS_POINTS_2D, FS_SPLAT);
    this.resolve = program(gl, VS_QUAD, FS_RESOLVE);
    this.spheres = program(gl, VS_SPHERES, FS_SPHERES);
    this.lines = program(gl, VS_LINES, FS_LINES);
    this.liquid2d = program(gl, VS_QUAD, FS_LIQUID_2D);
    this.liquidDepth = program(gl, VS_SPHERES, FS_LIQUID_DEPTH);
    this.liquidThickness = program(gl, VS_SPHERES, FS_LIQUID_THICKNESS);
    this.liquidFilter = program(gl, VS_QUAD, FS_LIQUID_FILTER);
    this.liquidShade = program(gl, VS_QUAD, FS_LIQUID_SHADE);
    this.floor = program(gl, VS_FLOOR, FS_FLOOR);
    this.floorVao = gl.createVertexArray();
    this.floorBuf = gl.createBuffer();
    this.liquidTargets = null;
    this.cmapTex = gl.createTexture();
    this.setColormap(defaultColormap);
    this.fluidVao = gl.createVertexArray();
    this.posBuf = gl.createBuffer();
    this.valBuf = gl.createBuffer();
    this.boundaryVao = gl.createVertexArray();
    this.boundaryBuf = gl.createBuffer();
    this.boxVao = gl.createVertexArray();
    this.boxBuf = gl.createBuffer();
    this.emptyVao = gl.createVertexArray();
    this.capacity = 0;
    this.count = 0;
    this.boundaryCount = 0;
    this.scene = null;
    this.view = { style: 'particles', lo: 0, hi: 1, pointScale: 1, showBoundary: true };
    this.camera = { yaw: -0.65, pitch: 0.42, distance: 1, target: [0, 0, 0] };
    this.viewM = new Float32Array(16);
    this.projM = new Float32Array(16);
    this.xform = new Float32Array(4);
    this.sumTarget = null;
  }

  /// Uploads a colour map by name.
  setColormap(name) {
    const gl = this.gl;
    gl.bindTexture(gl.TEXTURE_2D, this.cmapTex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA8, 256, 1, 0, gl.RGBA, gl.UNSIGNED_BYTE, colormapTable(name));
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  }

  /// A new scene: {dimension, domain: {min, max}, spacing, supportRadius, boundary (Float32Array), count}.
  setScene(scene) {
    const gl = this.gl;
    this.scene = scene;
    const dim = scene.dimension;
    this.ensureCapacity(scene.count, dim);
    // Boundary particles: in 3D only obstacles (those inside the tank), the walls are drawn as a box.
    let boundary = scene.boundary;
    if (dim === 3) boundary = insideDomain(boundary, scene.domain, scene.spacing * 0.5);
    this.boundaryCount = boundary.length / dim;
    gl.bindVertexArray(this.boundaryVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.boundaryBuf);
    gl.bufferData(gl.ARRAY_BUFFER, boundary, gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, dim, gl.FLOAT, false, 0, 0);
    gl.disableVertexAttribArray(1);
    gl.vertexAttrib1f(1, 0);
    gl.bindVertexArray(this.boxVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.boxBuf);
    gl.bufferData(gl.ARRAY_BUFFER, boxEdges(scene.domain), gl.STATIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    const mn = scene.domain.min, mx = scene.domain.max;
    if (dim === 3) {
      const y = mn[1];
      gl.bindVertexArray(this.floorVao);
      gl.bindBuffer(gl.ARRAY_BUFFER, this.floorBuf);
      gl.bufferData(gl.ARRAY_BUFFER, new Float32Array([mn[0], y, mn[2], mx[0], y, mn[2], mx[0], y, mx[2],
        mn[0], y, mn[2], mx[0], y, mx[2], mn[0], y, mx[2]]), gl.STATIC_DRAW);
      gl.enableVertexAttribArray(0);
      gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 0, 0);
    }
    gl.bindVertexArray(null);
    this.camera.target = [(mn[0] + mx[0]) / 2, (mn[1] + mx[1]) / 2, ((mn[2] || 0) + (mx[2] || 0)) / 2];
    this.camera.distance = 1.9 * Math.hypot(mx[0] - mn[0], mx[1] - mn[1], (mx[2] || 0) - (mn[2] || 0));
    this.count = 0;
  }

  ensureCapacity(count, dim) {
    if (count <= this.capacity && dim === this.capDim) return;
    const gl = this.gl;
    this.capacity = Math.max(count, 1);
    this.capDim = dim;
    gl.bindVertexArray(this.fluidVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.posBuf);
    gl.bufferData(gl.ARRAY_BUFFER, this.capacity * dim * 4, gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, dim, gl.FLOAT, false, 0, 0);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.valBuf);
    gl.bufferData(gl.ARRAY_BUFFER, this.capacity * 4, gl.DYNAMIC_DRAW);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 1, gl.FLOAT, false, 0, 0);
    gl.bindVertexArray(null);
  }

  /// One frame of particle data: typed arrays (views, any length >= needed) and the particle count.
  upload(positions, field, count) {
    const gl = this.gl;
    const dim = this.scene.dimension;
    this.ensureCapacity(count, dim);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.posBuf);
    gl.bufferSubData(gl.ARRAY_BUFFER, 0, positions, 0, count * dim);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.valBuf);
    gl.bufferSubData(gl.ARRAY_BUFFER, 0, field, 0, count);
    this.count = count;
  }

  /// Matches the drawing buffer to the element size and device pixel ratio.
  resize() {
    const dpr = Math.min(window.devicePixelRatio || 1, 2);
    const w = Math.max(1, Math.round(this.canvas.clientWidth * dpr));
    const h = Math.max(1, Math.round(this.canvas.clientHeight * dpr));
    if (this.canvas.width !== w || this.canvas.height !== h) {
      this.canvas.width = w;
      this.canvas.height = h;
    }
    this.dpr = dpr;
  }

  /// 2D: pixels per metre and the clip transform that fits the domain into the canvas.
  layout2d() {
    const { min, max } = this.scene.domain;
    const w = this.canvas.width, h = this.canvas.height;
    const dw = max[0] - min[0], dh = max[1] - min[1];
    const s = Math.min(w / dw, h / dh) * 0.94;
    const cx = (min[0] + max[0]) / 2, cy = (min[1] + max[1]) / 2;
    this.xform[0] = (2 * s) / w;
    this.xform[1] = (2 * s) / h;
    this.xform[2] = (-cx * 2 * s) / w;
    this.xform[3] = (-cy * 2 * s) / h;
    this.pxPerMetre = s;
    return s;
  }

  /// 3D: view and projection matrices of the orbit camera.
  layout3d() {
    const c = this.camera;
    const cp = Math.cos(c.pitch), sp = Math.sin(c.pitch);
    const eye = [c.target[0] + c.distance * cp * Math.sin(c.yaw), c.target[1] + c.distance * sp,
                 c.target[2] + c.distance * cp * Math.cos(c.yaw)];
    this.eye = eye;
    mat4.lookAt(this.viewM, eye, c.target, [0, 1, 0]);
    mat4.perspective(this.projM, (40 * Math.PI) / 180, this.canvas.width / this.canvas.height, c.distance * 0.02,
                     c.distance * 10);
  }

  /// Orbit by a drag of (dx, dy) CSS pixels; zoom by a factor.
  orbit(dx, dy) {
    this.camera.yaw -= dx * 0.008;
    this.camera.pitch = Math.max(-1.5, Math.min(1.5, this.camera.pitch + dy * 0.008));
  }
  zoom(factor) {
    this.camera.distance = Math.max(0.05, Math.min(100, this.camera.distance * factor));
  }

  /// World position under a CSS-pixel point: the domain plane in 2D; in 3D the plane through the camera
  /// target facing the camera.
  screenToWorld(cssX, cssY) {
    if (!this.scene) return [0, 0, 0];
    const px = cssX * this.dpr, py = cssY * this.dpr;
    const w = this.canvas.width, h = this.canvas.height;
    if (this.scene.dimension === 2) {
      this.layout2d();
      const nx = (px / w) * 2 - 1, ny = 1 - (py / h) * 2;
      return [(nx - this.xform[2]) / this.xform[0], (ny - this.xform[3]) / this.xform[1], 0];
    }
    this.layout3d();
    // Camera basis from the view matrix rows.
    const v = this.viewM;
    const right = [v[0], v[4], v[8]], up = [v[1], v[5], v[9]], back = [v[2], v[6], v[10]];
    const f = this.projM[5], aspect = w / h;
    const nx = ((px / w) * 2 - 1) * (aspect / f), ny = (1 - (py / h) * 2) / f;
    const dir = [0, 1, 2].map((k) => right[k] * nx + up[k] * ny - back[k]);
    // Plane through target with normal `back`: eye + t dir, (p - target) . back = 0.
    const e = this.eye, t0 = this.camera.target;
    const denom = dir[0] * back[0] + dir[1] * back[1] + dir[2] * back[2];
    const t = ((t0[0] - e[0]) * back[0] + (t0[1] - e[1]) * back[1] + (t0[2] - e[2]) * back[2]) / denom;
    return [e[0] + t * dir[0], e[1] + t * dir[1], e[2] + t * dir[2]];
  }

  ensureSumTarget(w, h) {
    const gl = this.gl;
    if (this.sumTarget && this.sumTarget.w === w && this.sumTarget.h === h) return this.sumTarget;
    if (this.sumTarget) {
      gl.deleteTexture(this.sumTarget.tex);
      gl.deleteFramebuffer(this.sumTarget.fbo);
    }
    const tex = gl.createTexture();
    gl.bindTexture(gl.TEXTURE_2D, tex);
    gl.texImage2D(gl.TEXTURE_2D, 0, gl.RGBA16F, w, h, 0, gl.RGBA, gl.HALF_FLOAT, null);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
    gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
    const fbo = gl.createFramebuffer();
    gl.bindFramebuffer(gl.FRAMEBUFFER, fbo);
    gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, tex, 0);
    const ok = gl.checkFramebufferStatus(gl.FRAMEBUFFER) === gl.FRAMEBUFFER_COMPLETE;
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    this.sumTarget = ok ? { tex, fbo, w, h } : null;
    if (!ok) this.floatTargets = false;
    return this.sumTarget;
  }

  /// Whether the continuous (splatted) field view is available here.
  get continuousAvailable() {
    return this.floatTargets;
  }

  /// Whether the liquid view is available here (it renders into float textures: EXT_color_buffer_float).
  get liquidAvailable() {
    return this.floatTargets;
  }

  /// The 3D liquid view's render targets at w x h: the background (RGBA8 + depth), the eye depth and a
  /// scratch copy for the filter (R32F) and the thickness (R16F, blended additively). Null if incomplete.
  ensureLiquidTargets(w, h) {
    const gl = this.gl;
    const t = this.liquidTargets;
    if (t && t.w === w && t.h === h) return t;
    if (t) {
      [t.scene, t.depth, t.tmp, t.thick].forEach((x) => gl.deleteTexture(x));
      [t.sceneFbo, t.depthFbo, t.tmpFbo, t.thickFbo].forEach((x) => gl.deleteFramebuffer(x));
      gl.deleteRenderbuffer(t.zbuf);
    }
    const tex = (internal, format, type, filter) => {
      const x = gl.createTexture();
      gl.bindTexture(gl.TEXTURE_2D, x);
      gl.texImage2D(gl.TEXTURE_2D, 0, internal, w, h, 0, format, type, null);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MIN_FILTER, filter);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_MAG_FILTER, filter);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
      gl.texParameteri(gl.TEXTURE_2D, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
      return x;
    };
    const zbuf = gl.createRenderbuffer();
    gl.bindRenderbuffer(gl.RENDERBUFFER, zbuf);
    gl.renderbufferStorage(gl.RENDERBUFFER, gl.DEPTH_COMPONENT24, w, h);
    let ok = true;
    const fbo = (color, depth) => {
      const f = gl.createFramebuffer();
      gl.bindFramebuffer(gl.FRAMEBUFFER, f);
      gl.framebufferTexture2D(gl.FRAMEBUFFER, gl.COLOR_ATTACHMENT0, gl.TEXTURE_2D, color, 0);
      if (depth) gl.framebufferRenderbuffer(gl.FRAMEBUFFER, gl.DEPTH_ATTACHMENT, gl.RENDERBUFFER, depth);
      ok = ok && gl.checkFramebufferStatus(gl.FRAMEBUFFER) === gl.FRAMEBUFFER_COMPLETE;
      return f;
    };
    const n = {
      w, h, zbuf,
      scene: tex(gl.RGBA8, gl.RGBA, gl.UNSIGNED_BYTE, gl.LINEAR),
      depth: tex(gl.R32F, gl.RED, gl.FLOAT, gl.NEAREST),
      tmp: tex(gl.R32F, gl.RED, gl.FLOAT, gl.NEAREST),
      thick: tex(gl.R16F, gl.RED, gl.HALF_FLOAT, gl.NEAREST),
    };
    n.sceneFbo = fbo(n.scene, zbuf);
    n.depthFbo = fbo(n.depth, zbuf);
    n.tmpFbo = fbo(n.tmp, null);
    n.thickFbo = fbo(n.thick, null);
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    this.liquidTargets = n;
    if (!ok) {
      this.floatTargets = false;
      return null;
    }
    return n;
  }

  render() {
    const gl = this.gl;
    this.resize();
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    gl.clearColor(0.07, 0.08, 0.1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    if (!this.scene) return;
    let lo = this.view.lo, hi = this.view.hi;
    if (!(hi > lo)) hi = lo + Math.max(1e-6, Math.abs(lo) * 1e-6);
    gl.activeTexture(gl.TEXTURE0);
    gl.bindTexture(gl.TEXTURE_2D, this.cmapTex);
    if (this.scene.dimension === 2) this.render2d(lo, hi);
    else this.render3d(lo, hi);
  }

  render2d(lo, hi) {
    const gl = this.gl;
    const s = this.layout2d();
    const size = Math.max(1.5, this.scene.spacing * s * this.view.pointScale);
    gl.disable(gl.DEPTH_TEST);
    const style = this.view.style;
    if ((style === 'continuous' || style === 'liquid') && this.floatTargets && this.count > 0) {
      const scale = 0.5;
      const w = Math.max(1, Math.round(this.canvas.width * scale)), h = Math.max(1, Math.round(this.canvas.height * scale));
      const target = this.ensureSumTarget(w, h);
      if (target) {
        gl.bindFramebuffer(gl.FRAMEBUFFER, target.fbo);
        gl.viewport(0, 0, w, h);
        gl.clearColor(0, 0, 0, 0);
        gl.clear(gl.COLOR_BUFFER_BIT);
        gl.enable(gl.BLEND);
        gl.blendFunc(gl.ONE, gl.ONE);
        const sp = this.splat;
        gl.useProgram(sp.p);
        gl.uniform4fv(sp.u.u_xform, this.xform);
        gl.uniform1f(sp.u.u_size, 2 * this.scene.supportRadius * s * scale);
        gl.uniform2f(sp.u.u_range, lo, hi);
        gl.uniform1f(sp.u.u_H, this.scene.supportRadius);
        gl.uniform1f(sp.u.u_volume, this.scene.spacing * this.scene.spacing);
        gl.bindVertexArray(this.fluidVao);
        gl.drawArrays(gl.POINTS, 0, this.count);
        gl.bindFramebuffer(gl.FRAMEBUFFER, null);
        gl.viewport(0, 0, this.canvas.width, this.canvas.height);
        gl.blendFunc(gl.SRC_ALPHA, gl.ONE_MINUS_SRC_ALPHA);
        const rp = style === 'liquid' ? this.liquid2d : this.resolve;
        gl.useProgram(rp.p);
        gl.activeTexture(gl.TEXTURE1);
        gl.bindTexture(gl.TEXTURE_2D, target.tex);
        gl.uniform1i(rp.u.u_sum, 1);
        gl.uniform1i(rp.u.u_cmap, 0);
        if (style === 'liquid') {
          gl.uniform1f(rp.u.u_level, LIQUID_LEVEL_2D);
          gl.uniform1f(rp.u.u_outline, 1.5 * this.dpr);
        }
        gl.activeTexture(gl.TEXTURE0);
        gl.bindVertexArray(this.emptyVao);
        gl.drawArrays(gl.TRIANGLES, 0, 3);
        gl.disable(gl.BLEND);
      }
    } else if (this.count > 0) {
      const pp = this.points2d;
      gl.useProgram(pp.p);
      gl.uniform4fv(pp.u.u_xform, this.xform);
      gl.uniform1f(pp.u.u_size, size);
      gl.uniform2f(pp.u.u_range, lo, hi);
      gl.uniform1i(pp.u.u_cmap, 0);
      gl.uniform4f(pp.u.u_solid, 0, 0, 0, 0);
      gl.bindVertexArray(this.fluidVao);
      gl.drawArrays(gl.POINTS, 0, this.count);
    }
    if (this.view.showBoundary && this.boundaryCount > 0) {
      const pp = this.points2d;
      gl.useProgram(pp.p);
      gl.uniform4fv(pp.u.u_xform, this.xform);
      gl.uniform1f(pp.u.u_size, size);
      gl.uniform2f(pp.u.u_range, 0, 1);
      gl.uniform4f(pp.u.u_solid, 0.55, 0.57, 0.6, 1);
      gl.bindVertexArray(this.boundaryVao);
      gl.drawArrays(gl.POINTS, 0, this.boundaryCount);
    }
    gl.bindVertexArray(null);
  }

  render3d(lo, hi) {
    const gl = this.gl;
    this.layout3d();
    if (this.view.style === 'liquid' && this.floatTargets && this.count > 0) {
      const t = this.ensureLiquidTargets(this.canvas.width, this.canvas.height);
      if (t) {
        this.renderLiquid3d(t);
        return;
      }
    }
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    const radius = 0.5 * this.scene.spacing * this.view.pointScale;
    const sp = this.spheres;
    gl.useProgram(sp.p);
    gl.uniformMatrix4fv(sp.u.u_view, false, this.viewM);
    gl.uniformMatrix4fv(sp.u.u_proj, false, this.projM);
    gl.uniform1f(sp.u.u_radius, radius);
    gl.uniform1f(sp.u.u_viewportH, this.canvas.height);
    gl.uniform2f(sp.u.u_range, lo, hi);
    gl.uniform1i(sp.u.u_cmap, 0);
    if (this.count > 0) {
      gl.uniform4f(sp.u.u_solid, 0, 0, 0, 0);
      gl.bindVertexArray(this.fluidVao);
      gl.drawArrays(gl.POINTS, 0, this.count);
    }
    if (this.view.showBoundary && this.boundaryCount > 0) {
      gl.uniform4f(sp.u.u_solid, 0.6, 0.62, 0.65, 1);
      gl.bindVertexArray(this.boundaryVao);
      gl.drawArrays(gl.POINTS, 0, this.boundaryCount);
    }
    this.drawBox();
    gl.bindVertexArray(null);
    gl.disable(gl.DEPTH_TEST);
  }

  drawBox() {
    const gl = this.gl;
    const lp = this.lines;
    gl.useProgram(lp.p);
    gl.uniformMatrix4fv(lp.u.u_view, false, this.viewM);
    gl.uniformMatrix4fv(lp.u.u_proj, false, this.projM);
    gl.uniform4f(lp.u.u_color, 0.7, 0.72, 0.76, 1);
    gl.bindVertexArray(this.boxVao);
    gl.drawArrays(gl.LINES, 0, 24);
  }

  /// Sphere-splat point sprites of the fluid (or boundary) particles with program `sp`.
  drawSpheres(sp, radius, vao, count) {
    const gl = this.gl;
    gl.useProgram(sp.p);
    gl.uniformMatrix4fv(sp.u.u_view, false, this.viewM);
    gl.uniformMatrix4fv(sp.u.u_proj, false, this.projM);
    gl.uniform1f(sp.u.u_radius, radius);
    gl.uniform1f(sp.u.u_viewportH, this.canvas.height);
    gl.bindVertexArray(vao);
    gl.drawArrays(gl.POINTS, 0, count);
  }

  /// 3D liquid view: background (floor, obstacles, box) to a texture, liquid depth and thickness, the
  /// depth filtered in two separable rounds, then shading onto the canvas and the box's edges on top.
  renderLiquid3d(t) {
    const gl = this.gl;
    const sc = this.scene;
    const mn = sc.domain.min, mx = sc.domain.max;
    const extent = Math.hypot(mx[0] - mn[0], mx[1] - mn[1], mx[2] - mn[2]);
    const radius = LIQUID_RADIUS * sc.spacing * this.view.pointScale;
    gl.viewport(0, 0, t.w, t.h);
    // Background.
    gl.bindFramebuffer(gl.FRAMEBUFFER, t.sceneFbo);
    gl.clearColor(0.07, 0.08, 0.1, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.LESS);
    const fp = this.floor;
    gl.useProgram(fp.p);
    gl.uniformMatrix4fv(fp.u.u_view, false, this.viewM);
    gl.uniformMatrix4fv(fp.u.u_proj, false, this.projM);
    gl.uniform1f(fp.u.u_tile, Math.max(mx[0] - mn[0], mx[2] - mn[2]) / 10);
    gl.bindVertexArray(this.floorVao);
    gl.drawArrays(gl.TRIANGLES, 0, 6);
    if (this.view.showBoundary && this.boundaryCount > 0) {
      gl.useProgram(this.spheres.p);
      gl.uniform2f(this.spheres.u.u_range, 0, 1);
      gl.uniform1i(this.spheres.u.u_cmap, 0);
      gl.uniform4f(this.spheres.u.u_solid, 0.6, 0.62, 0.65, 1);
      this.drawSpheres(this.spheres, 0.5 * sc.spacing * this.view.pointScale, this.boundaryVao, this.boundaryCount);
    }
    this.drawBox();
    // Eye-space depth of the nearest liquid surface, behind the background's depth.
    gl.bindFramebuffer(gl.FRAMEBUFFER, t.depthFbo);
    gl.clearColor(0, 0, 0, 0);
    gl.clear(gl.COLOR_BUFFER_BIT);
    this.drawSpheres(this.liquidDepth, radius, this.fluidVao, this.count);
    gl.disable(gl.DEPTH_TEST);
    // Thickness.
    gl.bindFramebuffer(gl.FRAMEBUFFER, t.thickFbo);
    gl.clear(gl.COLOR_BUFFER_BIT);
    gl.enable(gl.BLEND);
    gl.blendFunc(gl.ONE, gl.ONE);
    gl.useProgram(this.liquidThickness.p);
    gl.uniform1f(this.liquidThickness.u.u_volume, sc.spacing ** 3);
    this.drawSpheres(this.liquidThickness, 2 * sc.spacing, this.fluidVao, this.count);
    gl.disable(gl.BLEND);
    // Depth smoothing: horizontal into tmp, vertical back, twice.
    const flt = this.liquidFilter;
    gl.useProgram(flt.p);
    gl.uniform1f(flt.u.u_worldRadius, LIQUID_FILTER_RADIUS * sc.spacing);
    gl.uniform1f(flt.u.u_pxPerMetre, 0.5 * t.h * this.projM[5]);
    gl.uniform1f(flt.u.u_mu, LIQUID_FILTER_RANGE * sc.spacing);
    gl.uniform1i(flt.u.u_depth, 1);
    gl.bindVertexArray(this.emptyVao);
    gl.activeTexture(gl.TEXTURE1);
    for (let round = 0; round < 2; ++round) {
      gl.bindFramebuffer(gl.FRAMEBUFFER, t.tmpFbo);
      gl.bindTexture(gl.TEXTURE_2D, t.depth);
      gl.uniform2i(flt.u.u_dir, 1, 0);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
      gl.bindFramebuffer(gl.FRAMEBUFFER, t.depthFbo);
      gl.bindTexture(gl.TEXTURE_2D, t.tmp);
      gl.uniform2i(flt.u.u_dir, 0, 1);
      gl.drawArrays(gl.TRIANGLES, 0, 3);
    }
    // Shading onto the canvas, with the liquid's depth for the box drawn after.
    gl.bindFramebuffer(gl.FRAMEBUFFER, null);
    gl.viewport(0, 0, this.canvas.width, this.canvas.height);
    const sh = this.liquidShade;
    gl.useProgram(sh.p);
    gl.bindTexture(gl.TEXTURE_2D, t.depth);
    gl.activeTexture(gl.TEXTURE2);
    gl.bindTexture(gl.TEXTURE_2D, t.scene);
    gl.activeTexture(gl.TEXTURE3);
    gl.bindTexture(gl.TEXTURE_2D, t.thick);
    gl.activeTexture(gl.TEXTURE0);
    gl.uniform1i(sh.u.u_depth, 1);
    gl.uniform1i(sh.u.u_scene, 2);
    gl.uniform1i(sh.u.u_thick, 3);
    gl.uniformMatrix4fv(sh.u.u_proj, false, this.projM);
    const v = this.viewM;   // camera-to-world rotation: the transpose of the view matrix's rotation
    gl.uniformMatrix3fv(sh.u.u_camToWorld, false, [v[0], v[4], v[8], v[1], v[5], v[9], v[2], v[6], v[10]]);
    const k = 1 / (0.08 * extent);   // absorption scaled to the tank so small and large tanks read alike
    gl.uniform3f(sh.u.u_absorb, 2.2 * k, 0.9 * k, 0.45 * k);
    gl.uniform1f(sh.u.u_refract, 0.03);
    gl.enable(gl.DEPTH_TEST);
    gl.depthFunc(gl.ALWAYS);
    gl.drawArrays(gl.TRIANGLES, 0, 3);
    gl.depthFunc(gl.LESS);
    this.drawBox();
    gl.bindVertexArray(null);
    gl.disable(gl.DEPTH_TEST);
  }
}

/// The boundary particles strictly inside the domain (obstacles), as a new array (done once per scene).
function insideDomain(boundary, domain, margin) {
  const out = [];
  for (let i = 0; i < boundary.length; i += 3) {
    let inside = true;
    for (let d = 0; d < 3; ++d) {
      const x = boundary[i + d];
      if (x < domain.min[d] + margin || x > domain.max[d] - margin) inside = false;
    }
    if (inside) out.push(boundary[i], boundary[i + 1], boundary[i + 2]);
  }
  return new Float32Array(out);
}

/// The 12 edges of the domain box as 24 vertices.
function boxEdges(domain) {
  const a = domain.min, b = domain.max;
  const z0 = a[2] || 0, z1 = b[2] || 0;
  const c = [
    [a[0], a[1], z0], [b[0], a[1], z0], [b[0], b[1], z0], [a[0], b[1], z0],
    [a[0], a[1], z1], [b[0], a[1], z1], [b[0], b[1], z1], [a[0], b[1], z1],
  ];
  const e = [[0, 1], [1, 2], [2, 3], [3, 0], [4, 5], [5, 6], [6, 7], [7, 4], [0, 4], [1, 5], [2, 6], [3, 7]];
  const out = new Float32Array(72);
  e.forEach(([i, j], k) => {
    out.set(c[i], k * 6);
    out.set(c[j], k * 6 + 3);
  });
  return out;
}
