// The track plots, drawn with uPlot from the solver's samples:
//   - curvature and cant against distance, zones shaded (paper Figure 3)
//   - the four rail irregularities against distance (paper Figure 10)

import uPlot from 'uplot';
import 'uplot/dist/uPlot.min.css';
import type { TrackSamples, TrackSummary } from '../worker/protocol';

const DEG = 180 / Math.PI;
const ZONE_FILL: Record<string, string> = {
  curve: 'rgba(230, 159, 0, 0.13)',
  transition: 'rgba(120, 120, 120, 0.10)',
};

function zoneShading(zones: TrackSummary['zones']): uPlot.Plugin {
  return {
    hooks: {
      drawClear: (u: uPlot) => {
        const { ctx } = u;
        const { top, height } = u.bbox;
        ctx.save();
        for (const zone of zones) {
          const fill = ZONE_FILL[zone.zone];
          if (!fill) continue;
          const x0 = u.valToPos(zone.start_m / 1000, 'x', true);
          const x1 = u.valToPos(zone.end_m / 1000, 'x', true);
          ctx.fillStyle = fill;
          ctx.fillRect(x0, top, Math.max(x1 - x0, 1), height);
        }
        ctx.restore();
      },
    },
  };
}

function size(container: HTMLElement): { width: number; height: number } {
  const width = Math.max(280, Math.floor(container.clientWidth));
  return { width, height: Math.round(Math.min(360, Math.max(220, width * 0.42))) };
}

/** Keeps a plot as wide as its container. */
function follow(container: HTMLElement, plot: uPlot): ResizeObserver {
  const observer = new ResizeObserver(() => plot.setSize(size(container)));
  observer.observe(container);
  return observer;
}

const AXIS = { stroke: '#333', grid: { stroke: 'rgba(0,0,0,0.08)' }, ticks: { stroke: 'rgba(0,0,0,0.2)' } };

export interface Plots {
  destroy(): void;
}

/** Draws Figure 3 and Figure 10 into the two containers (replacing what was there). */
export function drawTrackPlots(
  geometryContainer: HTMLElement,
  irregularityContainer: HTMLElement,
  samples: TrackSamples,
  summary: TrackSummary,
): Plots {
  geometryContainer.replaceChildren();
  irregularityContainer.replaceChildren();
  const distanceKm = samples.s_m.map((s) => s / 1000);
  const curvaturePerKm = samples.curvature_per_m.map((k) => k * 1000);
  const cantDeg = samples.cant_rad.map((c) => c * DEG);

  const geometry = new uPlot(
    {
      ...size(geometryContainer),
      title: 'Curvature and cant against distance (paper Figure 3)',
      plugins: [zoneShading(summary.zones)],
      scales: { x: { time: false } },
      series: [
        { label: 's (km)', value: (_u, v) => (v == null ? '—' : v.toFixed(3)) },
        { label: 'curvature (1/km)', stroke: '#0072b2', width: 3, scale: 'k', value: (_u, v) => (v == null ? '—' : v.toFixed(4)) },
        { label: 'cant (°)', stroke: '#d55e00', width: 1.5, dash: [6, 4], scale: 'cant', value: (_u, v) => (v == null ? '—' : v.toFixed(3)) },
      ],
      axes: [
        { ...AXIS, label: 'distance s (km)' },
        { ...AXIS, scale: 'k', label: 'curvature (1/km)' },
        { ...AXIS, scale: 'cant', label: 'cant (°)', side: 1, grid: { show: false } },
      ],
    },
    [distanceKm, curvaturePerKm, cantDeg],
    geometryContainer,
  );

  const mm = (v: number | null) => (v == null ? '—' : v.toFixed(2));
  const irregularities = new uPlot(
    {
      ...size(irregularityContainer),
      title: 'Rail irregularities against distance (paper Figure 10)',
      // A study without irregularities gives a flat line at 0: show it on a ±1 mm axis.
      scales: { x: { time: false }, y: { range: (_u, min, max) => (min === max ? [min - 1, max + 1] : uPlot.rangeNum(min, max, 0.1, true)) } },
      series: [
        { label: 's (km)', value: (_u, v) => (v == null ? '—' : v.toFixed(3)) },
        { label: 'left lateral (mm)', stroke: '#0072b2', width: 1, value: (_u, v) => mm(v) },
        { label: 'left vertical (mm)', stroke: '#009e73', width: 1, value: (_u, v) => mm(v) },
        { label: 'right lateral (mm)', stroke: '#d55e00', width: 1, value: (_u, v) => mm(v) },
        { label: 'right vertical (mm)', stroke: '#cc79a7', width: 1, value: (_u, v) => mm(v) },
      ],
      axes: [
        { ...AXIS, label: 'distance s (km)' },
        { ...AXIS, label: 'deviation (mm)' },
      ],
    },
    [distanceKm, samples.left_lateral_mm, samples.left_vertical_mm, samples.right_lateral_mm, samples.right_vertical_mm],
    irregularityContainer,
  );

  const observers = [follow(geometryContainer, geometry), follow(irregularityContainer, irregularities)];
  return {
    destroy() {
      observers.forEach((observer) => observer.disconnect());
      geometry.destroy();
      irregularities.destroy();
    },
  };
}

/**
 * Sampling step for the plots: fine enough to show the shortest wavelengths of the D1 band
 * (3 m, EN 13848) on tracks up to 12 km, and never more than about 40 000 points.
 */
export function plotStep(lengthM: number): number {
  return Math.max(0.25, lengthM / 40_000);
}
