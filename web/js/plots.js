// Live plots (uPlot) of the density error and the total energy against simulated time. Points are kept in
// preallocated Float64Arrays; when full, every other point is dropped so the whole run stays visible.
import uPlot from '../vendor/uPlot.esm.js';

const CAPACITY = 4096;

export class Plots {
  /// `container`: element that receives two charts; `energyUnit`: "J" (3D) or "J/m" (2D).
  constructor(container) {
    this.container = container;
    this.t = new Float64Array(CAPACITY);
    this.avg = new Float64Array(CAPACITY);
    this.max = new Float64Array(CAPACITY);
    this.total = new Float64Array(CAPACITY);
    this.kinetic = new Float64Array(CAPACITY);
    this.n = 0;
    this.stride = 1;  // keep every stride-th sample offered
    this.offered = 0;
    this.dirty = false;
    this.charts = [];
    this.energyUnit = 'J/m';
    this.build();
  }

  build() {
    for (const c of this.charts) c.destroy();
    this.container.textContent = '';
    const width = Math.max(220, Math.min(360, this.container.clientWidth || 320));
    const axes = (label) => [
      { stroke: '#aab', grid: { stroke: '#2a2f3a' }, ticks: { stroke: '#2a2f3a' }, label: 'simulated time (s)', labelSize: 18, size: 34 },
      { stroke: '#aab', grid: { stroke: '#2a2f3a' }, ticks: { stroke: '#2a2f3a' }, label, labelSize: 18, size: 54 },
    ];
    const base = { width, height: 130, legend: { show: true }, cursor: { drag: { x: false, y: false } }, scales: { x: { time: false } } };
    this.densityChart = new uPlot({
      ...base,
      title: 'density error',
      axes: axes('%'),
      series: [{}, { label: 'avg %', stroke: '#4fc3f7', width: 1.5 }, { label: 'max %', stroke: '#ff8a65', width: 1 }],
    }, [[], [], []], this.container);
    this.energyChart = new uPlot({
      ...base,
      title: 'energy',
      axes: axes(this.energyUnit),
      series: [{}, { label: `total ${this.energyUnit}`, stroke: '#aed581', width: 1.5 }, { label: `kinetic ${this.energyUnit}`, stroke: '#ffd54f', width: 1 }],
    }, [[], [], []], this.container);
    this.charts = [this.densityChart, this.energyChart];
  }

  /// Starts a new run (a load, rebuild or reset); 2D energies are per metre of depth.
  clear(dimension) {
    const unit = dimension === 3 ? 'J' : 'J/m';
    this.n = 0;
    this.stride = 1;
    this.offered = 0;
    this.dirty = true;
    if (unit !== this.energyUnit) {
      this.energyUnit = unit;
      this.build();
    }
  }

  /// Offers one sample (called every frame).
  push(time, densityErrorAvg, densityErrorMax, kinetic, potential) {
    if (this.n > 0 && time <= this.t[this.n - 1]) return;  // paused: nothing new
    if (this.offered++ % this.stride !== 0) return;
    if (this.n === CAPACITY) {
      for (let i = 0; i < CAPACITY / 2; ++i) {
        this.t[i] = this.t[2 * i];
        this.avg[i] = this.avg[2 * i];
        this.max[i] = this.max[2 * i];
        this.total[i] = this.total[2 * i];
        this.kinetic[i] = this.kinetic[2 * i];
      }
      this.n = CAPACITY / 2;
      this.stride *= 2;
    }
    const i = this.n++;
    this.t[i] = time;
    this.avg[i] = densityErrorAvg * 100;
    this.max[i] = densityErrorMax * 100;
    this.total[i] = kinetic + potential;
    this.kinetic[i] = kinetic;
    this.dirty = true;
  }

  /// Redraws if there is something new (call a few times per second, not every frame).
  redraw() {
    if (!this.dirty || this.container.offsetParent === null) return;
    this.dirty = false;
    const n = this.n;
    this.densityChart.setData([this.t.subarray(0, n), this.avg.subarray(0, n), this.max.subarray(0, n)]);
    this.energyChart.setData([this.t.subarray(0, n), this.total.subarray(0, n), this.kinetic.subarray(0, n)]);
  }
}
