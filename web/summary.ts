// A readable summary of a study (schema 1, crate/src/study/schema.rs): vehicle bodies and
// spring-damper counts per suspension group, track sections and length, the speed for the
// study's NCA, design variables with bounds. The study has been validated by the solver before
// it gets here, but every access is still tolerant (a missing field shows "—"), and every
// study-provided string is inserted as text, never as HTML.

import type { TrackSummary } from '../worker/protocol';
import { GROUP_LABELS } from './editor-fields';

type Json = Record<string, unknown>;

const DASH = '—';

function obj(value: unknown): Json {
  return typeof value === 'object' && value !== null && !Array.isArray(value) ? (value as Json) : {};
}
function arr(value: unknown): unknown[] {
  return Array.isArray(value) ? value : [];
}
function num(value: unknown): number | null {
  return typeof value === 'number' && Number.isFinite(value) ? value : null;
}
function str(value: unknown): string {
  return typeof value === 'string' ? value : DASH;
}

/** Formats a number with `digits` significant digits, thousands grouped. */
export function fmt(value: number | null, digits = 4): string {
  if (value === null) return DASH;
  if (value === 0) return '0';
  const magnitude = Math.abs(value);
  if (magnitude >= 1e7 || magnitude < 1e-3) return value.toExponential(digits - 1).replace('e+', 'e');
  return Number(value.toPrecision(digits)).toLocaleString('en-GB', { maximumFractionDigits: 6 });
}

const DEG = 180 / Math.PI;
const GROUP_NAMES: Record<string, string> = GROUP_LABELS;

function el<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  text?: string,
  className?: string,
): HTMLElementTagNameMap[K] {
  const node = document.createElement(tag);
  if (text !== undefined) node.textContent = text;
  if (className) node.className = className;
  return node;
}

function table(caption: string, head: string[], rows: string[][], numericFrom = 1): HTMLElement {
  const wrap = el('div', undefined, 'table-wrap');
  const t = el('table');
  t.append(el('caption', caption));
  const headRow = el('tr');
  head.forEach((h, i) => headRow.append(el('th', h, i >= numericFrom ? 'num' : undefined)));
  t.append(el('thead'));
  t.tHead!.append(headRow);
  const body = el('tbody');
  for (const row of rows) {
    const tr = el('tr');
    row.forEach((cell, i) => tr.append(el('td', cell, i >= numericFrom ? 'num' : undefined)));
    body.append(tr);
  }
  t.append(body);
  wrap.append(t);
  return wrap;
}

function facts(items: [string, string][]): HTMLElement {
  const dl = el('dl', undefined, 'facts');
  for (const [term, value] of items) dl.append(el('dt', term), el('dd', value));
  return dl;
}

function range(values: number[], unit: string): string {
  if (values.length === 0) return DASH;
  const lo = Math.min(...values);
  const hi = Math.max(...values);
  return lo === hi ? `${fmt(lo)} ${unit}` : `${fmt(lo)} … ${fmt(hi)} ${unit}`;
}

function sectionRow(section: unknown, index: number): string[] {
  const s = obj(section);
  const kind = str(s.kind);
  const length = num(s.length);
  if (kind === 'curve') {
    const cant = num(s.cant);
    return [
      `${index + 1}`,
      `curve (${str(s.direction)})`,
      fmt(length),
      fmt(num(s.radius)),
      cant === null ? DASH : fmt(cant * DEG, 3),
    ];
  }
  if (kind === 'transition') {
    const k = num(s.end_curvature);
    const cant = num(s.end_cant);
    return [
      `${index + 1}`,
      'transition (clothoid)',
      fmt(length),
      k === null || k === 0 ? '∞ at end' : `${fmt(1 / Math.abs(k))} at end`,
      cant === null ? DASH : `${fmt(cant * DEG, 3)} at end`,
    ];
  }
  return [`${index + 1}`, kind, fmt(length), '∞', '0'];
}

function spectrumName(spectrum: unknown): string {
  const name = str(spectrum);
  const erri = /^erri_b176_(low|high)$/.exec(name);
  if (erri) return `ERRI B176 ${erri[1]}`;
  const fra = /^fra_(\d)$/.exec(name);
  return fra ? `FRA class ${fra[1]}` : name;
}

function irregularityText(irregularities: unknown): string {
  const irr = obj(irregularities);
  switch (irr.kind) {
    case 'none':
      return 'none (nominal geometry)';
    case 'synthetic':
      return `synthesised from the ${spectrumName(irr.spectrum)} PSD, seed ${String(irr.seed)}, wavelengths ${fmt(num(irr.wavelength_min))}–${fmt(num(irr.wavelength_max))} m`;
    case 'measured':
      return `measured, from ${str(irr.file)}`;
    case 'samples':
      return `measured, ${arr(irr.s).length} samples embedded in the study`;
    default:
      return DASH;
  }
}

function designVariableRow(variable: unknown, springDampers: Json[]): string[] {
  const v = obj(variable);
  if (v.kind === 'nca') {
    return ['NCA (non-compensated acceleration)', fmt(num(v.lower)), fmt(num(v.upper)), 'm/s²'];
  }
  const group = str(v.group);
  const property = str(v.property);
  const unit = property === 'k' ? 'N/m' : property === 'c' ? 'N·s/m' : '';
  let lower = num(v.lower);
  let upper = num(v.upper);
  const chi = num(v.chi);
  if (chi !== null && (lower === null || upper === null)) {
    // Table 6 as CONTRACTS.md reads it: χ·v0 … (2 − χ)·v0 around the group's value v0.
    const values = springDampers.filter((e) => e.group === group).map((e) => num(e[property])).filter((x) => x !== null);
    const v0 = values.length > 0 && values.every((x) => x === values[0]) ? values[0]! : null;
    if (v0 !== null) {
      lower = chi * v0;
      upper = (2 - chi) * v0;
    }
  }
  const name = `${group} ${property}${GROUP_NAMES[group] ? ` (${GROUP_NAMES[group]} ${property === 'k' ? 'stiffness' : 'damping'})` : ''}`;
  return [chi !== null ? `${name}, χ = ${fmt(chi)}` : name, fmt(lower), fmt(upper), unit];
}

/** Builds the summary of `study` (parsed JSON) with the solver's `track` summary. */
export function renderSummary(study: unknown, track: TrackSummary): HTMLElement {
  const root = el('div', undefined, 'summary');
  const s = obj(study);
  const vehicle = obj(s.vehicle);
  const bodies = arr(vehicle.bodies).map(obj);
  const springDampers = arr(vehicle.spring_dampers).map(obj);
  const trackSpec = obj(s.track);
  const run = obj(s.run);
  const homologation = obj(s.homologation);
  const objective = obj(s.objective);
  const optimiser = obj(s.optimiser);
  const wheelRail = obj(s.wheel_rail);
  const contact = obj(s.contact);
  const profile = (p: unknown) => {
    const kind = str(obj(p).kind);
    return kind === 'points' ? 'imported points' : kind.toUpperCase();
  };

  const intro = el('section', undefined, 'card');
  intro.append(el('h2', str(s.name)));
  if (typeof s.description === 'string' && s.description) intro.append(el('p', s.description));
  const speed = track.speed_mps;
  intro.append(
    facts([
      ['Schema', String(s.schema ?? DASH)],
      ['NCA', `${fmt(track.nca_mps2)} m/s²`],
      ['Speed for this NCA', `${fmt(speed)} m/s (${fmt(speed * 3.6)} km/h)`],
      ['Track length', `${fmt(track.length_m / 1000)} km`],
      ['Output rate', `${fmt(num(run.output_rate_hz))} Hz`],
      ['Wheel / rail', `${profile(wheelRail.wheel_profile)} wheel on ${profile(wheelRail.rail_profile)} rail, rolling radius ${fmt(num(wheelRail.nominal_rolling_radius))} m`],
      ['Contact', `friction coefficient ${fmt(num(contact.friction_coefficient))}, ${str(contact.creep_model)} creep forces`],
      ['Homologation', `${arr(homologation.quantities).length} quantities, α = ${fmt(num(homologation.alpha))}, β = ${fmt(num(homologation.beta))}`],
      ['Objective', `μ = ${fmt(num(objective.mu))}`],
      ['Optimiser', `budget ${String(optimiser.budget ?? DASH)} runs, seed ${String(optimiser.seed ?? DASH)}`],
    ]),
  );
  root.append(intro);

  const vehicleCard = el('section', undefined, 'card wide');
  vehicleCard.append(el('h2', `Vehicle: ${bodies.length} bodies, ${springDampers.length} spring-dampers`));
  vehicleCard.append(
    table(
      'Bodies',
      ['Body', 'Role', 'Mass (kg)', 'Ixx, Iyy, Izz (kg·m²)', 'Centre of mass (m)'],
      bodies.map((b) => [
        str(b.name),
        str(b.role),
        fmt(num(b.mass)),
        arr(b.inertia).map((x) => fmt(num(x), 3)).join(', '),
        arr(b.centre_of_mass).map((x) => fmt(num(x), 3)).join(', '),
      ]),
      2,
    ),
  );
  const groups = [...new Set(springDampers.map((e) => str(e.group)))];
  vehicleCard.append(
    table(
      'Spring-dampers by suspension group',
      ['Group', 'Elements', 'k', 'c'],
      groups.map((g) => {
        const members = springDampers.filter((e) => str(e.group) === g);
        const ks = members.map((e) => num(e.k)).filter((x) => x !== null);
        const cs = members.map((e) => num(e.c)).filter((x) => x !== null);
        return [GROUP_NAMES[g] ? `${g} (${GROUP_NAMES[g]})` : g, `${members.length}`, range(ks, 'N/m'), range(cs, 'N·s/m')];
      }),
    ),
  );
  root.append(vehicleCard);

  const trackCard = el('section', undefined, 'card wide');
  const sections = arr(trackSpec.sections);
  const zones = track.zones;
  trackCard.append(el('h2', `Track: ${sections.length} sections × ${String(trackSpec.repeats ?? DASH)}, ${fmt(track.length_m)} m`));
  trackCard.append(
    facts([
      ['Gauge', `${fmt(num(trackSpec.gauge))} m`],
      ['Rail cant', num(trackSpec.rail_cant_one_in) === null ? DASH : `1:${fmt(num(trackSpec.rail_cant_one_in))}`],
      ['Irregularities', irregularityText(trackSpec.irregularities)],
      [
        'Zones',
        (['tangent', 'transition', 'curve'] as const)
          .map((z) => {
            const of = zones.filter((zone) => zone.zone === z);
            return `${of.length} ${z} (${fmt(of.reduce((sum, zone) => sum + zone.end_m - zone.start_m, 0))} m)`;
          })
          .join(', '),
      ],
      [
        'Irregularity std (D1 band)',
        `left lateral ${fmt(track.irregularity_std_d1_mm.left_lateral, 3)} mm, left vertical ${fmt(track.irregularity_std_d1_mm.left_vertical, 3)} mm, right lateral ${fmt(track.irregularity_std_d1_mm.right_lateral, 3)} mm, right vertical ${fmt(track.irregularity_std_d1_mm.right_vertical, 3)} mm`,
      ],
    ]),
  );
  trackCard.append(
    table('Sections of one repeat', ['#', 'Kind', 'Length (m)', 'Radius (m)', 'Cant (°)'], sections.map(sectionRow), 2),
  );
  root.append(trackCard);

  const designCard = el('section', undefined, 'card');
  const variables = arr(s.design_variables);
  designCard.append(el('h2', `Design variables: ${variables.length}`));
  designCard.append(
    table('Design variables and bounds', ['Variable', 'Lower', 'Upper', 'Unit'], variables.map((v) => designVariableRow(v, springDampers))),
  );
  // Short cards side by side, the wide tables below.
  root.replaceChildren(intro, designCard, vehicleCard, trackCard);
  return root;
}
