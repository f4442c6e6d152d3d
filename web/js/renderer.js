// WebGL2 renderer: particles as round point sprites (2D), a kernel-splatted continuous field (2D), and shaded
// sphere impostors with an orbit camera (3D). Colours come from a 256x1 colour-map texture indexed by the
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
    gl.bindVertexArray(null);
    const mn = scene.domain.min, mx = scene.domain.max;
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
    if (this.view.style === 'continuous' && this.floatTargets && this.count > 0) {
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
        const rp = this.resolve;
        gl.useProgram(rp.p);
        gl.activeTexture(gl.TEXTURE1);
        gl.bindTexture(gl.TEXTURE_2D, target.tex);
        gl.uniform1i(rp.u.u_sum, 1);
        gl.uniform1i(rp.u.u_cmap, 0);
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
    const lp = this.lines;
    gl.useProgram(lp.p);
    gl.uniformMatrix4fv(lp.u.u_view, false, this.viewM);
    gl.uniformMatrix4fv(lp.u.u_proj, false, this.projM);
    gl.uniform4f(lp.u.u_color, 0.7, 0.72, 0.76, 1);
    gl.bindVertexArray(this.boxVao);
    gl.drawArrays(gl.LINES, 0, 24);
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
