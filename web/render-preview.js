/*
 * render-preview.js: a printer card's layer preview: the layer the printer is at (or the one
 * the slider picked) drawn by gcode-layers.js (window.GcodeLayers) as SVG, its title, the
 * slider with ticks at the live and the mesh pause layer, the toggles and the feature legend.
 * What it shows comes from previewOf() (view.js).
 */
import { el, setText, show, setClass, setAttr } from './dom-helpers.js';
import { actions } from './actions.js';
import { previewOf } from './view.js';

const STATUS_TEXT = {
  waiting: 'Waiting for the job’s plates…',
  none: 'No G-code for this plate.',
  loading: 'Loading the plate’s G-code…',
  ready: '',
};

function domId(name) {
  return name.replace(/[^A-Za-z0-9_-]/g, '_');
}

// The preview's elements, into the card c (c.preview is the preview).
export function makePreview(c, name) {
  c.previewTitle = el('p', { class: 'preview-label', testid: 'preview-label' });
  c.svgBox = el('div', { class: 'svg-box' });
  c.ticks = el('datalist', { id: 'ticks-' + domId(name) });
  c.slider = el('input', { type: 'range', class: 'layer-slider', testid: 'layer-slider', min: '0', max: '0', step: '1', value: '0', list: c.ticks.id, 'aria-label': 'Layer' });
  c.slider.addEventListener('input', () => actions.scrub(name, Number(c.slider.value)));
  c.follow = el('button', { type: 'button', class: 'btn btn-small', testid: 'follow-live' }, 'Follow live');
  c.follow.addEventListener('click', () => actions.followLive(name));
  const toggle = (testid, label, option) => {
    const input = el('input', { type: 'checkbox', testid: testid });
    input.addEventListener('change', () => actions.previewOption(name, option, input.checked));
    return { input: input, label: el('label', { class: 'check small' }, input, ' ' + label) };
  };
  c.travels = toggle('travel-toggle', 'travels', 'travels');
  c.features = toggle('feature-toggle', 'features', 'features');
  c.zoom = toggle('zoom-toggle', 'zoom', 'zoom');
  c.previewStatus = el('p', { class: 'preview-status muted', testid: 'preview-status' });
  c.legend = el('p', { class: 'legend' });
  c.preview = el('div', { class: 'card-preview' },
    c.previewTitle, c.svgBox, c.ticks, c.slider,
    el('div', { class: 'preview-bar' }, c.travels.label, c.features.label, c.zoom.label, c.follow),
    c.legend, c.previewStatus);
}

export function renderPreview(s, name, c) {
  const p = previewOf(s, name);
  show(c.preview, !!p);
  setClass(c.body, 'with-preview', !!p);
  if (!p) {
    if (c.svgBox.firstChild) c.svgBox.replaceChildren();
    c.svgBox.dataset.sig = '';
    return;
  }
  renderControls(c, p);
  if (p.status !== 'ready') {
    setText(c.previewTitle, 'Layer preview');
    show(c.legend, false);
    return;
  }
  if (p.layers > 0) renderSlider(c, p);
  const layer = p.model.layers[p.index];
  renderTitle(c, p, layer);
  renderLegend(c, p, layer);
  renderLayerSvg(c, p, name);
}

// The status line, and which of the slider, drawing, toggles and "Follow live" show.
function renderControls(c, p) {
  const statusText = p.status === 'error' ? 'Could not load the G-code: ' + (p.error || 'error') : STATUS_TEXT[p.status];
  setText(c.previewStatus, statusText);
  show(c.previewStatus, !!statusText);
  const ready = p.status === 'ready' && p.layers > 0;
  show(c.slider, ready);
  show(c.svgBox, p.status === 'ready');
  show(c.follow, ready && !p.follow);
  c.travels.input.checked = p.travels;
  c.features.input.checked = p.features;
  c.zoom.input.checked = p.zoom;
}

function renderSlider(c, p) {
  const model = p.model;
  setAttr(c.slider, 'max', String(p.layers - 1));
  if (c.slider.value !== String(p.index)) c.slider.value = String(p.index);
  setAttr(c.slider, 'aria-valuetext', 'layer index ' + p.index);
  const tickSig = model.meshPauseLayer + '/' + model.bondingLayer + '/' + p.current;
  if (c.ticks.dataset.sig !== tickSig) {
    c.ticks.dataset.sig = tickSig;
    c.ticks.replaceChildren(...[p.current, model.meshPauseLayer].filter((v) => v >= 0).map((v) => el('option', { value: String(v) })));
  }
}

// "Layer N of M · Z … · live · …"
function renderTitle(c, p, layer) {
  if (layer) {
    const number = layer.number !== null && layer.number !== undefined ? layer.number : p.index;
    const total = p.jobLayers || p.layers;
    const tags = [];
    if (p.index === p.current) tags.push('live');
    if (layer.meshPause) tags.push('mesh goes on after this layer');
    if (layer.bonding) tags.push('bonds through the mesh');
    if (layer.z !== null && layer.z !== undefined) tags.unshift('Z ' + Math.round(layer.z * 1000) / 1000);
    setText(c.previewTitle, 'Layer ' + number + ' of ' + total + (tags.length ? ' · ' + tags.join(' · ') : ''));
  } else {
    setText(c.previewTitle, 'No layers in this G-code');
  }
  setClass(c.previewTitle, 'is-live', p.index === p.current);
}

// The legend of feature colours, when shown by feature.
function renderLegend(c, p, layer) {
  const features = p.features && layer ? Array.from(new Set(layer.extrusions.map((x) => x.type || ''))) : [];
  const legendSig = features.join('\u0000');
  if (c.legend.dataset.sig !== legendSig) {
    c.legend.dataset.sig = legendSig;
    c.legend.replaceChildren(...features.map((f) =>
      el('span', { class: 'legend-item' }, svgSwatch(window.GcodeLayers.featureColor(f)), ' ' + (f || 'extrusion'))));
  }
  show(c.legend, features.length > 0);
}

// The layer as SVG (gcode-layers.js writes it as text; parsed as SVG, never as HTML).
function renderLayerSvg(c, p, name) {
  const model = p.model;
  const sig = [p.key, p.index, p.travels, p.features, p.zoom, p.bed.width, p.bed.depth, model.meshPauseLayer].join('|');
  if (c.svgBox.dataset.sig === sig) return;
  c.svgBox.dataset.sig = sig;
  const svgText = window.GcodeLayers.layerSvg(model, p.index, {
    bedWidth: p.bed.width,
    bedDepth: p.bed.depth,
    travels: p.travels,
    features: p.features,
    zoom: p.zoom,
    id: 'zf-' + domId(name),
  });
  const doc = new DOMParser().parseFromString(svgText, 'image/svg+xml');
  const root = doc.documentElement;
  if (!root || root.nodeName !== 'svg' || doc.getElementsByTagName('parsererror').length) {
    c.svgBox.replaceChildren(el('p', { class: 'muted' }, 'Could not draw this layer.'));
  } else {
    const svg = document.importNode(root, true);
    svg.setAttribute('data-testid', 'layer-svg');
    svg.setAttribute('class', 'layer-svg');
    c.svgBox.replaceChildren(svg);
  }
}

// A colour swatch as a tiny SVG (no inline style attributes: the page's CSP forbids them).
function svgSwatch(color) {
  const ns = 'http://www.w3.org/2000/svg';
  const svg = document.createElementNS(ns, 'svg');
  svg.setAttribute('viewBox', '0 0 10 10');
  svg.setAttribute('class', 'swatch');
  svg.setAttribute('aria-hidden', 'true');
  const r = document.createElementNS(ns, 'rect');
  r.setAttribute('width', '10');
  r.setAttribute('height', '10');
  r.setAttribute('rx', '2');
  r.setAttribute('fill', /^#[0-9a-fA-F]{3,8}$/.test(color) ? color : '#888');
  svg.append(r);
  return svg;
}
