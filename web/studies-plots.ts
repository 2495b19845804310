// The plots of the preliminary studies, drawn with uPlot (bars with uPlot.paths.bars):
//   - grouped bars: one group per category (a CV quantity, a design variable), one bar per series
//     (a scenario), with an optional reference line (100 % of the limit) — paper Figures 11, 12, 19;
//   - lines against a numeric x (track length, x_k), each line optionally marked at one point
//     (where a CV settles) — paper Figures 14–17, 18;
// and the PNG export of a drawn plot (its title painted above the canvas, then canvas.toBlob).

import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';

/** Colour-blind-safe palette (Okabe–Ito, then Tol's muted). */
export const PALETTE = [
  '#0072b2', '#d55e00', '#009e73', '#cc79a7', '#e69f00', '#56b4e9', '#000000',
  '#882255', '#44aa99', '#999933', '#aa4499', '#661100', '#6699cc', '#888888',
];

const AXIS = { stroke: '#333', grid: { stroke: 'rgba(0,0,0,0.08)' }, ticks: { stroke: 'rgba(0,0,0,0.2)' } };

export interface StudyPlot {
  readonly plot: uPlot;
  readonly title: string;
  destroy(): void;
}

function size(container: HTMLElement, height = 300): { width: number; height: number } {
  return { width: Math.max(280, Math.floor(container.clientWidth || 600)), height };
}

function hold(container: HTMLElement, plot: uPlot, title: string, height: number): StudyPlot {
  const observer = new ResizeObserver(() => plot.setSize(size(container, height)));
  observer.observe(container);
  return {
    plot,
    title,
    destroy() {
      observer.disconnect();
      plot.destroy();
    },
  };
}

const fixed = (digits: number) => (_u: uPlot, v: number | null) => (v == null || !Number.isFinite(v) ? '—' : v.toFixed(digits));

export interface BarSeries {
  label: string;
  /** One value per category (null: no bar, e.g. a derailed run). */
  values: (number | null)[];
  colour: string;
}

export interface BarOptions {
  title: string;
  categories: string[];
  series: BarSeries[];
  yLabel: string;
  /** A horizontal reference line (e.g. 100 % of the limit). */
  reference?: { value: number; label: string };
  height?: number;
  digits?: number;
}

/**
 * Grouped bars. The x axis is a fine grid of bar slots: category c, series s sits at
 * c + (s − (S − 1)/2)·w with w = 0.8/S, and every series has values only at its own slots, so
 * uPlot.paths.bars draws each bar once, 0.9 of a slot wide.
 */
export function drawBars(container: HTMLElement, options: BarOptions): StudyPlot {
  container.replaceChildren();
  const S = Math.max(1, options.series.length);
  const slot = 0.8 / S;
  const xs: number[] = [];
  const columns: (number | null)[][] = options.series.map(() => []);
  options.categories.forEach((_name, c) => {
    options.series.forEach((_s, s) => {
      xs.push(c + (s - (S - 1) / 2) * slot);
      options.series.forEach((series, t) => columns[t]!.push(t === s ? (series.values[c] ?? null) : null));
    });
  });
  const bars = uPlot.paths.bars!({ size: [0.9, 64, 1], align: 0 });
  const series: uPlot.Series[] = [
    { label: 'category', value: (_u, v) => (v == null ? '—' : (options.categories[Math.round(v)] ?? '')) },
    ...options.series.map((s) => ({
      label: s.label,
      stroke: s.colour,
      fill: s.colour,
      width: 0,
      paths: bars,
      points: { show: false },
      spanGaps: false,
      value: fixed(options.digits ?? 1),
    })),
  ];
  const data: uPlot.AlignedData = [xs, ...columns];
  const reference = options.reference;
  if (reference) {
    series.push({ label: reference.label, stroke: '#b00020', width: 1.5, dash: [6, 4], points: { show: false }, value: fixed(0) });
    data.push(xs.map(() => reference.value));
  }
  const n = options.categories.length;
  const height = options.height ?? 300;
  const plot = new uPlot(
    {
      ...size(container, height),
      title: options.title,
      scales: {
        x: { time: false, range: () => [-0.5, Math.max(0.5, n - 0.5)] },
        y: { range: (_u, _min, max) => [0, uPlot.rangeNum(0, Math.max(max, reference?.value ?? 0, 1e-9), 0.1, true)[1]] },
      },
      series,
      axes: [
        {
          ...AXIS,
          splits: () => options.categories.map((_c, i) => i),
          values: () => options.categories,
          grid: { show: false },
          // Slanted names when they would not fit side by side.
          ...(n > 6 ? { rotate: -35, size: 70 } : {}),
        },
        { ...AXIS, label: options.yLabel },
      ],
      legend: { live: false },
      cursor: { show: false },
    },
    data,
    container,
  );
  return hold(container, plot, options.title, height);
}

export interface LineSeries {
  label: string;
  values: (number | null)[];
  colour: string;
  dash?: number[];
  /** Index into x of a point to mark with a ring (e.g. where the CV settles). */
  mark?: number | null;
}

export interface LineOptions {
  title: string;
  x: number[];
  xLabel: string;
  yLabel: string;
  series: LineSeries[];
  /** A vertical dashed line at this x (e.g. the group's settling length). */
  vertical?: { x: number; label: string } | null;
  height?: number;
  digits?: number;
}

/** Lines against x, each optionally ringed at one point; an optional vertical marker. */
export function drawLines(container: HTMLElement, options: LineOptions): StudyPlot {
  container.replaceChildren();
  const marks: uPlot.Plugin = {
    hooks: {
      draw: (u: uPlot) => {
        const { ctx } = u;
        ctx.save();
        const vertical = options.vertical;
        if (vertical) {
          const px = u.valToPos(vertical.x, 'x', true);
          ctx.strokeStyle = '#b00020';
          ctx.setLineDash([6, 4]);
          ctx.lineWidth = 1.5;
          ctx.beginPath();
          ctx.moveTo(px, u.bbox.top);
          ctx.lineTo(px, u.bbox.top + u.bbox.height);
          ctx.stroke();
          ctx.setLineDash([]);
          ctx.fillStyle = '#b00020';
          ctx.font = `${Math.round(11 * devicePixelRatio)}px sans-serif`;
          ctx.fillText(vertical.label, px + 4, u.bbox.top + 14 * devicePixelRatio);
        }
        options.series.forEach((s, index) => {
          const at = s.mark;
          const y = at == null ? null : s.values[at];
          const x = at == null ? undefined : options.x[at];
          if (y == null || x === undefined || !u.series[index + 1]?.show) return;
          ctx.strokeStyle = s.colour;
          ctx.lineWidth = 2;
          ctx.beginPath();
          ctx.arc(u.valToPos(x, 'x', true), u.valToPos(y, 'y', true), 5 * devicePixelRatio, 0, 2 * Math.PI);
          ctx.stroke();
        });
        ctx.restore();
      },
    },
  };
  const height = options.height ?? 320;
  const plot = new uPlot(
    {
      ...size(container, height),
      title: options.title,
      plugins: [marks],
      scales: { x: { time: false } },
      series: [
        { label: options.xLabel, value: fixed(3) },
        ...options.series.map((s) => ({
          label: s.label,
          stroke: s.colour,
          width: 1.5,
          dash: s.dash,
          points: { show: true, size: 4 },
          value: fixed(options.digits ?? 3),
        })),
      ],
      axes: [
        { ...AXIS, label: options.xLabel },
        { ...AXIS, label: options.yLabel },
      ],
    },
    [options.x, ...options.series.map((s) => s.values)],
    container,
  );
  return hold(container, plot, options.title, height);
}

/** The plot as a PNG: its title painted above the canvas on a white background. */
export function plotPng(plot: StudyPlot): Promise<Blob> {
  const source = plot.plot.ctx.canvas;
  const band = Math.round(28 * devicePixelRatio);
  const canvas = document.createElement('canvas');
  canvas.width = source.width;
  canvas.height = source.height + band;
  const ctx = canvas.getContext('2d');
  if (!ctx) return Promise.reject(new Error('no 2D canvas for the PNG'));
  ctx.fillStyle = '#fff';
  ctx.fillRect(0, 0, canvas.width, canvas.height);
  ctx.fillStyle = '#222';
  ctx.font = `600 ${Math.round(14 * devicePixelRatio)}px sans-serif`;
  ctx.fillText(plot.title, Math.round(8 * devicePixelRatio), Math.round(19 * devicePixelRatio));
  ctx.drawImage(source, 0, band);
  return new Promise((resolve, reject) =>
    canvas.toBlob((blob) => (blob ? resolve(blob) : reject(new Error('canvas.toBlob gave nothing'))), 'image/png'),
  );
}
