// The uniform grid by counting sort, once per step: atomic counts per cell, an exclusive prefix scan
// (one workgroup walking the cells in blocks of 256 with a running total up to SINGLE_SCAN_CELLS cells, where
// a dispatch costs more than the work; beyond, a per-block scan, a scan of the block sums and the block
// offsets added), a scatter of the particles into cell
// order, and the copy of the sorted positions and velocities back. Cells are H wide, so a particle's
// neighbours lie in the 3^D cells around it; each row of three cells along x is one contiguous range.
//
//     const grid = new GridSort(device, dim, params, buffers);
//     grid.encode(encoder);   // pos, vel now in cell order; cellStart[c]..cellStart[c + 1] is cell c
import { WG, WG_REDUCE, prelude, encodeDispatches, pipeline, bindGroup } from './common.js';

/// Grids up to this many cells are scanned by one workgroup in one dispatch.
export const SINGLE_SCAN_CELLS = 1 << 16;

const scanStep = /* wgsl */ `
  for (var off = 1u; off < ${WG_REDUCE}u; off = off * 2u) {
    var t = 0u;
    if (l >= off) { t = tmp[l - off]; }
    workgroupBarrier();
    tmp[l] = tmp[l] + t;
    workgroupBarrier();
  }`;

/// Grid build and particle reordering. `b` holds the shared buffers: params, pos, vel, posSorted,
/// velSorted, keys (cell, rank per particle), cellCount, cellStart (fluid cells C + 1 entries first),
/// blockSums.
export class GridSort {
  /// Builds the pipelines for dimension `dim`; `cells` is the grid's cell count C.
  constructor(device, dim, b, n, cells) {
    this.device = device;
    this.b = b;
    this.n = n;
    this.cells = cells;
    this.dim = dim;
    const pre = prelude(dim);
    const count = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read_write> keys: array<vec2<u32>>;
@group(0) @binding(3) var<storage, read_write> cellCount: array<atomic<u32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let c = cellIndex(cellCoord(pos[i].xyz));
  keys[i] = vec2<u32>(c, atomicAdd(&cellCount[c], 1u));
}`, 'main', 'grid.count');
    const scanBlocks = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> cellCount: array<u32>;
@group(0) @binding(2) var<storage, read_write> cellStart: array<u32>;
@group(0) @binding(3) var<storage, read_write> blockSums: array<u32>;
var<workgroup> tmp: array<u32, ${WG_REDUCE}>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(global_invocation_id) g: vec3<u32>,
    @builtin(local_invocation_index) l: u32, @builtin(workgroup_id) w: vec3<u32>) {
  let c = g.x;
  var v = 0u;
  if (c < P.gridDims.w) { v = cellCount[c]; }
  tmp[l] = v;
  workgroupBarrier();
  ${scanStep}
  if (c < P.gridDims.w) { cellStart[c] = tmp[l] - v; }
  if (l == ${WG_REDUCE - 1}u) { blockSums[w.x] = tmp[l]; }
}`, 'main', 'grid.scanBlocks');
    const scanSums = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read_write> cellStart: array<u32>;
@group(0) @binding(2) var<storage, read_write> blockSums: array<u32>;
var<workgroup> tmp: array<u32, ${WG_REDUCE}>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(local_invocation_index) l: u32) {
  let blocks = (P.gridDims.w + ${WG_REDUCE - 1}u) / ${WG_REDUCE}u;
  var carry = 0u;
  for (var base = 0u; base < blocks; base = base + ${WG_REDUCE}u) {
    let k = base + l;
    var v = 0u;
    if (k < blocks) { v = blockSums[k]; }
    tmp[l] = v;
    workgroupBarrier();
    ${scanStep}
    if (k < blocks) { blockSums[k] = carry + tmp[l] - v; }
    carry = carry + tmp[${WG_REDUCE - 1}u];
    workgroupBarrier();
  }
  if (l == 0u) { cellStart[P.gridDims.w] = carry; }
}`, 'main', 'grid.scanSums');
    const scanAll = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> cellCount: array<u32>;
@group(0) @binding(2) var<storage, read_write> cellStart: array<u32>;
var<workgroup> tmp: array<u32, ${WG_REDUCE}>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(local_invocation_index) l: u32) {
  let C = P.gridDims.w;
  var carry = 0u;
  for (var base = 0u; base < C; base = base + ${WG_REDUCE}u) {
    let c = base + l;
    var v = 0u;
    if (c < C) { v = cellCount[c]; }
    tmp[l] = v;
    workgroupBarrier();
    ${scanStep}
    if (c < C) { cellStart[c] = carry + tmp[l] - v; }
    carry = carry + tmp[${WG_REDUCE - 1}u];
    workgroupBarrier();
  }
  if (l == 0u) { cellStart[C] = carry; }
}`, 'main', 'grid.scanAll');
    const addOffsets = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read_write> cellStart: array<u32>;
@group(0) @binding(2) var<storage, read> blockSums: array<u32>;
@compute @workgroup_size(${WG_REDUCE}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let c = g.x;
  if (c >= P.gridDims.w) { return; }
  cellStart[c] = cellStart[c] + blockSums[c / ${WG_REDUCE}u];
}`, 'main', 'grid.addOffsets');
    const scatter = pipeline(device, `${pre}
@group(0) @binding(1) var<storage, read> pos: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> vel: array<vec4<f32>>;
@group(0) @binding(3) var<storage, read> keys: array<vec2<u32>>;
@group(0) @binding(4) var<storage, read> cellStart: array<u32>;
@group(0) @binding(5) var<storage, read_write> posSorted: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> velSorted: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let k = keys[i];
  let dst = cellStart[k.x] + k.y;
  posSorted[dst] = pos[i];
  velSorted[dst] = vel[i];
}`, 'main', 'grid.scatter');
    const scan = cells <= SINGLE_SCAN_CELLS ? [[scanAll, [b.params, b.cellCount, b.cellStart], 1]] : [
      [scanBlocks, [b.params, b.cellCount, b.cellStart, b.blockSums], Math.ceil(cells / WG_REDUCE)],
      [scanSums, [b.params, b.cellStart, b.blockSums], 1],
      [addOffsets, [b.params, b.cellStart, b.blockSums], Math.ceil(cells / WG_REDUCE)],
    ];
    this.passes = [
      [count, [b.params, b.pos, b.keys, b.cellCount], Math.ceil(n / WG)],
      ...scan,
      [scatter, [b.params, b.pos, b.vel, b.keys, b.cellStart, b.posSorted, b.velSorted], Math.ceil(n / WG)],
    ].map(([pipe, bufs, groups]) => ({ pipe, group: bindGroup(device, pipe, bufs), groups }));
  }

  /// Records, after encode(), the reordering of one more per-particle vec4 buffer `src` (a solver's state that
  /// follows the particles) into the new cell order, through posSorted.
  encodeReorder(encoder, src) {
    if (!this.reorderPipe) {
      this.reorderPipe = pipeline(this.device, `${prelude(this.dim)}
@group(0) @binding(1) var<storage, read> src: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> keys: array<vec2<u32>>;
@group(0) @binding(3) var<storage, read> cellStart: array<u32>;
@group(0) @binding(4) var<storage, read_write> sorted: array<vec4<f32>>;
@compute @workgroup_size(${WG}) fn main(@builtin(global_invocation_id) g: vec3<u32>) {
  let i = g.x;
  if (i >= P.counts.x) { return; }
  let k = keys[i];
  sorted[cellStart[k.x] + k.y] = src[i];
}`, 'main', 'grid.reorder');
      this.reorderGroups = new Map();
    }
    const b = this.b;
    if (!this.reorderGroups.has(src)) {
      this.reorderGroups.set(src, bindGroup(this.device, this.reorderPipe, [b.params, src, b.keys, b.cellStart, b.posSorted]));
    }
    encodeDispatches(encoder, [{ pipe: this.reorderPipe, group: this.reorderGroups.get(src), groups: Math.ceil(this.n / WG) }], 'groups');
    encoder.copyBufferToBuffer(b.posSorted, 0, src, 0, this.n * 16);
  }

  /// Records one grid build and reordering into `encoder` (outside any pass).
  encode(encoder) {
    const b = this.b;
    encoder.clearBuffer(b.cellCount, 0, this.cells * 4);
    encodeDispatches(encoder, this.passes, 'groups');
    const bytes = this.n * 16;
    encoder.copyBufferToBuffer(b.posSorted, 0, b.pos, 0, bytes);
    encoder.copyBufferToBuffer(b.velSorted, 0, b.vel, 0, bytes);
  }
}
