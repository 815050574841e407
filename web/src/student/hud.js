// Heads-up display of the student view: editable process parameters (sent as control
// set_params), technique figures, simulation and network figures, connection banner,
// display toggles and the temperature legend. Figures in the units a welder uses; what goes on
// the wire is SI.
import { inferno, legendTicks } from '../render/colormap.js';

const el = (tag, attrs = {}, ...children) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v; else if (k.startsWith('on')) e.addEventListener(k.slice(2), v); else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
};

// welder unit -> SI factor for each editable parameter
export const PARAM_FIELDS = [
  { key: 'current', label: 'Current', unit: 'A', toSI: 1, min: 10, max: 600, step: 5 },
  { key: 'voltage', label: 'Voltage', unit: 'V', toSI: 1, min: 5, max: 50, step: 0.5 },
  { key: 'wire_feed', label: 'Wire feed', unit: 'm/min', toSI: 1 / 60, min: 0, max: 25, step: 0.1 },
  { key: 'travel_speed', label: 'Travel speed', unit: 'mm/s', toSI: 1e-3, min: 0, max: 50, step: 0.5 },
];

export class Hud {
  constructor(root, { readOnly = false, onParams, onToggle, onControl } = {}) {
    this.root = root;
    this.readOnly = readOnly;
    this.values = {};
    this.banner = el('div', { class: 'banner', id: 'connection-banner' }, 'connecting…');
    this.inputs = {};
    const form = el('form', { class: 'panel params', id: 'params-form', onsubmit: (e) => {
      e.preventDefault();
      const params = {};
      for (const f of PARAM_FIELDS) {
        const v = Number(this.inputs[f.key].value);
        if (Number.isFinite(v)) params[f.key] = v * f.toSI;
      }
      onParams?.(params);
    } }, el('h3', {}, 'Process'));
    for (const f of PARAM_FIELDS) {
      const input = el('input', { type: 'number', id: `param-${f.key}`, min: f.min, max: f.max, step: f.step });
      if (readOnly) input.disabled = true;
      this.inputs[f.key] = input;
      form.append(el('label', {}, `${f.label} `, input, ` ${f.unit}`));
    }
    if (!readOnly) {
      form.append(el('button', { type: 'submit', id: 'apply-params' }, 'Apply'));
      for (const op of ['pause', 'resume', 'reset']) {
        form.append(' ', el('button', { type: 'button', id: `control-${op}`, onclick: () => onControl?.(op) }, op[0].toUpperCase() + op.slice(1)));
      }
    }
    this.figures = el('div', { class: 'panel figures', id: 'technique' });
    this.sim = el('div', { class: 'panel sim', id: 'sim-figures' });
    const toggle = (id, label, key) => {
      const cb = el('input', { type: 'checkbox', id });
      cb.addEventListener('change', () => onToggle?.(key, cb.checked));
      return el('label', {}, cb, ` ${label}`);
    };
    this.legend = el('canvas', { width: 180, height: 14, id: 'legend' });
    this.legendLabels = el('div', { class: 'legend-labels' });
    this.legendBox = el('div', { class: 'legend', hidden: '' }, this.legend, this.legendLabels);
    this.toggles = el('div', { class: 'panel toggles' },
      toggle('toggle-temperature', 'temperature map (T)', 'temperature'),
      toggle('toggle-raw', 'raw particles (R)', 'raw'),
      this.legendBox);
    this.status = el('div', { class: 'status', id: 'status-line' });
    this.help = el('div', { class: 'help' });
    root.append(this.banner, el('div', { class: 'left' }, form, this.toggles), el('div', { class: 'right' }, this.figures, this.sim), this.status, this.help);
  }

  setConnection(label, ok) {
    this.banner.textContent = label;
    this.banner.classList.toggle('ok', !!ok);
    this.banner.dataset.state = ok ? 'open' : 'down';
  }

  /** Fills the form from the session's current parameters (SI), unless the user is editing. */
  setParams(params) {
    for (const f of PARAM_FIELDS) {
      if (params?.[f.key] === undefined) continue;
      const input = this.inputs[f.key];
      if (document.activeElement === input) continue;
      input.value = +(params[f.key] / f.toSI).toFixed(2);
    }
  }

  setTechnique(f) {
    const fmt = (v, d) => (Number.isFinite(v) ? v.toFixed(d) : '–');
    this.figures.innerHTML = '';
    this.figures.append(el('h3', {}, 'Technique'),
      row('Travel speed', `${fmt(f.travelSpeedMmS, 1)} mm/s`, 'fig-travel-speed'),
      row('Work angle', `${fmt(f.workAngleDeg, 0)}°`, 'fig-work-angle'),
      row('Travel angle', `${fmt(Math.abs(f.travelAngleDeg), 0)}° ${f.travelAngleDeg >= 0 ? 'push' : 'drag'}`, 'fig-travel-angle'),
      row('CTWD', `${fmt(f.ctwdMm, 1)} mm`, 'fig-ctwd'),
      row('Arc', f.arc ? 'ON' : 'off', 'fig-arc'));
  }

  setSim(s) {
    const fmt = (v, d, unit = '') => (Number.isFinite(v) ? `${v.toFixed(d)}${unit}` : '–');
    this.sim.innerHTML = '';
    this.sim.append(el('h3', {}, 'Simulation'),
      row('Session', s.status ?? '–', 'sim-status'),
      row('Real-time factor', fmt(s.rtf, 2), 'sim-rtf'),
      row('Frame rate', fmt(s.fps, 0, ' fps'), 'sim-fps'),
      row('Latency', fmt(s.latencyMs, 0, ' ms'), 'sim-latency'),
      row('Particles', s.particles ?? '–', 'sim-particles'),
      row('Molten', s.pool ?? '–', 'sim-pool'),
      row('Snapshots', s.snapshots ?? '–', 'sim-snapshots'));
  }

  showLegend(show, range) {
    this.legendBox.hidden = !show;
    if (!show) return;
    const ctx = this.legend.getContext('2d');
    for (let x = 0; x < this.legend.width; x++) {
      const c = inferno(x / (this.legend.width - 1));
      ctx.fillStyle = `rgb(${c.map((v) => Math.round(v * 255)).join(',')})`;
      ctx.fillRect(x, 0, 1, this.legend.height);
    }
    this.legendLabels.innerHTML = '';
    for (const T of legendTicks(range, 4)) this.legendLabels.append(el('span', {}, `${Math.round(T)} K`));
  }

  setStatus(text) {
    this.status.textContent = text;
  }

  setHelp(text) {
    this.help.textContent = text;
  }
}

function row(label, value, id) {
  return el('div', { class: 'row' }, el('span', {}, label), el('b', { id }, String(value)));
}
