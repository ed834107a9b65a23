// Live plots (uPlot) against interactions: precision, recall and balanced
// accuracy (the paper's figures), and samples and components per class. The
// legend under each plot shows the values under the cursor.

import uPlot from 'uplot';
import { h } from './dom.js';

const PALETTE = ['#4e79a7', '#f28e2b', '#59a14f', '#e15759', '#76b7b2', '#edc948', '#b07aa1', '#ff9da7', '#9c755f', '#bab0ac'];

/** A plot of some metrics columns against `iteration`, resized with its box. */
export class MetricPlot {
  /**
   * @param {HTMLElement} root
   * @param {{title: string, series: {key: string, label: string, colour?: string, dash?: number[]}[], unitRange?: boolean}} spec
   */
  constructor(root, spec) {
    this.root = root;
    this.spec = spec;
    this.scheduled = false;
    this.box = h('div', { class: 'plot' });
    root.append(this.box);
    this.plot = new uPlot(this.options(), this.empty(), this.box);
    this.resizeObserver = new ResizeObserver(() => this.resize());
    this.resizeObserver.observe(root);
  }

  options() {
    return {
      title: this.spec.title,
      width: Math.max(200, this.box.clientWidth || 400),
      height: this.spec.height || 190,
      scales: { x: { time: false }, y: this.spec.unitRange ? { range: [0, 1] } : { auto: true } },
      axes: [{ label: 'interactions', labelSize: 18, size: 30, stroke: '#ccc', grid: { stroke: '#333' }, ticks: { stroke: '#444' },
        incrs: [1, 2, 5, 10, 20, 25, 50, 100, 200, 250, 500, 1000] },
        { stroke: '#ccc', grid: { stroke: '#333' }, ticks: { stroke: '#444' } }],
      series: [{ label: 'iteration' }, ...this.spec.series.map((s, i) => ({
        label: s.label,
        stroke: s.colour || PALETTE[i % PALETTE.length],
        dash: s.dash,
        width: 1.5,
        spanGaps: false,
        value: (u, v) => (v === null || v === undefined ? '—' : Number.isInteger(v) ? String(v) : v.toFixed(3)),
      }))],
      legend: { live: true },
      cursor: { drag: { x: true, y: false } },
    };
  }

  empty() { return [[], ...this.spec.series.map(() => [])]; }

  /** Replaces the data: x values and one column per series (nulls make gaps). */
  setData(xs, columns) {
    this.data = [xs, ...columns];
    if (this.scheduled) return;
    this.scheduled = true;
    requestAnimationFrame(() => {
      this.scheduled = false;
      this.plot.setData(this.data);
    });
  }

  /** Points on the plot now (x values that uPlot holds). */
  points() { return this.plot.data[0].length; }

  resize() {
    const w = Math.max(200, this.box.clientWidth);
    if (w !== this.plot.width) this.plot.setSize({ width: w, height: this.plot.height });
  }

  destroy() {
    this.resizeObserver.disconnect();
    this.plot.destroy();
  }
}

/** The quality plot of one run. */
export function qualityPlot(root) {
  return new MetricPlot(root, {
    title: 'Quality against ground truth', unitRange: true,
    series: [
      { key: 'precision', label: 'precision', colour: '#4e79a7' },
      { key: 'recall', label: 'recall', colour: '#f28e2b' },
      { key: 'balanced_accuracy', label: 'balanced accuracy', colour: '#59a14f' },
    ],
  });
}

/** The samples and components plot of one run. */
export function countsPlot(root) {
  return new MetricPlot(root, {
    title: 'Samples and components per class',
    series: [
      { key: 'samples_effect', label: 'samples effect', colour: '#e15759' },
      { key: 'samples_no_effect', label: 'samples no effect', colour: '#76b7b2' },
      { key: 'components_effect', label: 'components effect', colour: '#e15759', dash: [6, 4] },
      { key: 'components_no_effect', label: 'components no effect', colour: '#76b7b2', dash: [6, 4] },
    ],
  });
}

/** Columns of `rows` (sorted by iteration) for a plot's series. */
export function columnsOf(plot, rows) {
  const xs = rows.map((r) => r.iteration);
  const cols = plot.spec.series.map((s) => rows.map((r) => (r[s.key] === undefined ? null : r[s.key])));
  return [xs, cols];
}

export { PALETTE };
