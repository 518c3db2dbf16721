/*
 * gcode-layers.js: G-code → layers, and one layer as SVG, for zipfabd's web page.
 *
 * Browser: defines the global `GcodeLayers`. Node: `module.exports`. No dependencies, no DOM.
 *
 *   const model = GcodeLayers.parse(text);
 *   model.layers[i] = {index, number, z, line, extrusions: [{x0,y0,x1,y1,type}],
 *                      travels: [{x0,y0,x1,y1}], bounds, meshPause, bonding}
 *   model.meshPauseLayer   index of the layer after which the mesh pause happens, or -1
 *   model.bondingLayer     index of the first layer printed over the mesh, or -1
 *   model.meshBox          bounds of the bonding layer's extrusions, or null
 *   GcodeLayers.layerIndexOfNumber(model, job.layer)  → index of the layer zipfabd reports
 *   GcodeLayers.markMeshPause(model, index)   → sets the pause layer when the file has no marker
 *   GcodeLayers.layerSvg(model, index, {bedWidth, bedDepth, meshBox?, travels?, previous?,
 *                                       features?, zoom?, id?})  → SVG string
 *
 * What it reads:
 * - G0/G1 with X Y Z E (F is ignored), G2/G3 arcs (I J centre, or R), cut into short chords;
 *   G90/G91 (XYZ, and E as well while G91 is on, as Marlin and Klipper do), M82/M83 (E),
 *   G92 (any axis; no axis: all zero), G20/G21, G28 (the homed axes' position is unknown until
 *   a move or G92 sets it: no travel is drawn from the home corner).
 * - Layers: ";LAYER_CHANGE" (PrusaSlicer) when the file has any; else ";LAYER:<n>" (Cura and
 *   zipfab; `number` keeps n, which is what zipfabd reports as job.layer); else a new layer at
 *   each extruding move whose Z differs from the layer's. ";Z:<z>" gives a marked layer its Z.
 *   Moves before the first marker (start G-code, purge line) are not part of any layer.
 * - ";TYPE:<feature>" names the feature of the extrusions that follow.
 * - Mesh pause markers: "@pause mesh ...", ";@pause mesh ..." and ";PAUSE:mesh ...". The layer
 *   after which the pause happens is the one named by layer=/after_layer= when layers are
 *   numbered, else the layer the marker is in (or, when that layer has not extruded yet, the
 *   last one before it that has).
 * - An extrusion is an XY move whose E grows; any other XY move is a travel (retracting wipes
 *   included). Z-only and E-only moves draw nothing.
 */
(function (root, factory) {
  const api = factory();
  if (typeof module === 'object' && module && module.exports) module.exports = api;
  else root.GcodeLayers = api;
})(typeof globalThis !== 'undefined' ? globalThis : this, function () {
  'use strict';

  const TAU = 2 * Math.PI;
  const ARC_SEGMENT_MM = 1; // chord length for arcs (Marlin's MAX_ARC_SEGMENT_MM)
  const ARC_MIN_SEGMENTS_PER_TURN = 72; // Marlin's MIN_CIRCLE_SEGMENTS
  const ARC_MAX_SEGMENTS = 4096;
  const Z_EPSILON = 1e-4;
  const E_EPSILON = 1e-9;

  const COMMAND = /^([GM])(\d+)(?:\.\d+)?/;
  const WORD = /([A-Za-z])[ \t]*([-+]?(?:\d+\.?\d*|\.\d+))/g;
  const MESH_HOST = /^@pause[ \t]+mesh(?=[ \t]|$)/;
  const MESH_COMMENT = /^PAUSE:mesh(?=[ \t]|$)/;

  function emptyBounds() {
    return { minX: Infinity, minY: Infinity, maxX: -Infinity, maxY: -Infinity };
  }
  function grow(b, x, y) {
    if (x < b.minX) b.minX = x;
    if (x > b.maxX) b.maxX = x;
    if (y < b.minY) b.minY = y;
    if (y > b.maxY) b.maxY = y;
  }
  function finite(b) {
    return b && Number.isFinite(b.minX) ? b : null;
  }

  // "layer=3 z=0.900 mode=m0" → {layer: "3", z: "0.900", mode: "m0"}
  function attributes(text) {
    const out = {};
    const re = /([A-Za-z_]+)=(\S+)/g;
    let m;
    while ((m = re.exec(text)) !== null) out[m[1]] = m[2];
    return out;
  }

  function parse(text) {
    const src = String(text == null ? '' : text);
    const mode = /^[ \t]*;[ \t]*LAYER_CHANGE[ \t]*\r?$/m.test(src)
      ? 'layer_change'
      : /^[ \t]*;[ \t]*LAYER:[ \t]*-?\d+/m.test(src)
        ? 'layer_n'
        : 'z';

    const layers = [];
    const pauses = [];
    let cur = null;
    let pendingTravels = []; // z mode: travels since the last extrusion, given to the next layer
    let preamble = 0; // segments before the first layer marker
    let x = 0, y = 0, z = 0, e = 0;
    let knownX = false, knownY = false;
    let relXYZ = false, relE_M83 = false;
    let unit = 1;
    let feature = null;
    let lineNo = 0;

    function startLayer(number, zValue) {
      cur = {
        index: layers.length,
        number: number,
        z: zValue,
        line: lineNo,
        extrusions: [],
        travels: [],
        bounds: null,
        meshPause: false,
        bonding: false,
      };
      layers.push(cur);
    }

    function addSegment(x0, y0, x1, y1, z1, extruding) {
      if (mode === 'z') {
        if (extruding) {
          if (!cur || cur.z === null || Math.abs(z1 - cur.z) > Z_EPSILON) startLayer(layers.length, z1);
          if (pendingTravels.length) {
            for (const t of pendingTravels) cur.travels.push(t);
            pendingTravels = [];
          }
          cur.extrusions.push({ x0: x0, y0: y0, x1: x1, y1: y1, type: feature });
        } else {
          pendingTravels.push({ x0: x0, y0: y0, x1: x1, y1: y1 });
        }
        return;
      }
      if (!cur) {
        preamble++;
        return;
      }
      if (extruding) {
        if (cur.z === null) cur.z = z1;
        cur.extrusions.push({ x0: x0, y0: y0, x1: x1, y1: y1, type: feature });
      } else {
        cur.travels.push({ x0: x0, y0: y0, x1: x1, y1: y1 });
      }
    }

    function meshPauseAt(text) {
      const attrs = attributes(text);
      const n = attrs.after_layer !== undefined ? attrs.after_layer : attrs.layer;
      const number = n !== undefined && /^-?\d+$/.test(n) ? parseInt(n, 10) : null;
      const zAttr = attrs.z !== undefined && Number.isFinite(Number(attrs.z)) ? Number(attrs.z) : null;
      let position = cur ? cur.index : -1;
      // A marker right after a layer change (before anything of the new layer was extruded)
      // pauses after the layer before it.
      while (position >= 0 && layers[position].extrusions.length === 0 && position > 0) position--;
      pauses.push({ line: lineNo, text: text, number: number, z: zAttr, position: position, layer: -1 });
    }

    // Split the text without copying it into one big array of lines.
    const length = src.length;
    let start = 0;
    while (start < length) {
      let end = src.indexOf('\n', start);
      if (end < 0) end = length;
      let raw = src.slice(start, end);
      start = end + 1;
      lineNo++;
      if (raw.length && raw.charCodeAt(raw.length - 1) === 13) raw = raw.slice(0, -1);

      let code = raw;
      let comment = null;
      const semi = raw.indexOf(';');
      if (semi >= 0) {
        code = raw.slice(0, semi);
        comment = raw.slice(semi + 1).trim();
      }
      code = code.trim();

      if (comment) {
        if (comment === 'LAYER_CHANGE') {
          if (mode === 'layer_change') startLayer(layers.length, null);
        } else if (comment.startsWith('LAYER:')) {
          if (mode === 'layer_n') {
            const m = /^LAYER:[ \t]*(-?\d+)/.exec(comment);
            if (m) startLayer(parseInt(m[1], 10), null);
          }
        } else if (comment.startsWith('Z:')) {
          const v = Number(comment.slice(2).trim());
          if (cur && mode !== 'z' && cur.z === null && Number.isFinite(v) && cur.extrusions.length === 0) cur.z = v;
        } else if (comment.startsWith('TYPE:')) {
          feature = comment.slice(5).trim() || null;
        } else if (MESH_COMMENT.test(comment) || MESH_HOST.test(comment)) {
          meshPauseAt(comment);
        }
      }
      if (!code) continue;
      if (code.charCodeAt(0) === 64 /* @ */) {
        if (MESH_HOST.test(code)) meshPauseAt(code);
        continue;
      }
      // Line numbers and checksums as a host sends them: "N12 G1 X5*71".
      if (code[0] === 'N' || code[0] === 'n') code = code.replace(/^[Nn]\d+[ \t]*/, '');
      const star = code.indexOf('*');
      if (star >= 0) code = code.slice(0, star).trim();

      const cm = COMMAND.exec(code.toUpperCase());
      if (!cm) continue;
      const letter = cm[1];
      const number = parseInt(cm[2], 10);
      const rest = code.slice(cm[0].length);
      const w = {};
      WORD.lastIndex = 0;
      let m;
      while ((m = WORD.exec(rest)) !== null) w[m[1].toUpperCase()] = parseFloat(m[2]);

      if (letter === 'G') {
        if (number === 0 || number === 1 || number === 2 || number === 3) {
          const relE = relE_M83 || relXYZ;
          const nx = w.X !== undefined ? (relXYZ ? x + w.X * unit : w.X * unit) : x;
          const ny = w.Y !== undefined ? (relXYZ ? y + w.Y * unit : w.Y * unit) : y;
          const nz = w.Z !== undefined ? (relXYZ ? z + w.Z * unit : w.Z * unit) : z;
          let de = 0;
          if (w.E !== undefined) de = relE ? w.E * unit : w.E * unit - e;
          const fromKnown = knownX && knownY;
          if (w.X !== undefined) knownX = true;
          if (w.Y !== undefined) knownY = true;
          const moved = nx !== x || ny !== y;
          if (number <= 1 || !fromKnown) {
            if (fromKnown && moved) addSegment(x, y, nx, ny, nz, de > E_EPSILON);
          } else {
            arc(number === 2, nx, ny, nz, de, w);
          }
          x = nx;
          y = ny;
          z = nz;
          e += de;
        } else if (number === 90) {
          relXYZ = false;
        } else if (number === 91) {
          relXYZ = true;
        } else if (number === 92) {
          const none = w.X === undefined && w.Y === undefined && w.Z === undefined && w.E === undefined;
          if (none || w.X !== undefined) { x = none ? 0 : w.X * unit; knownX = true; }
          if (none || w.Y !== undefined) { y = none ? 0 : w.Y * unit; knownY = true; }
          if (none || w.Z !== undefined) z = none ? 0 : w.Z * unit;
          if (none || w.E !== undefined) e = none ? 0 : w.E * unit;
        } else if (number === 20) {
          unit = 25.4;
        } else if (number === 21) {
          unit = 1;
        } else if (number === 28) {
          const all = w.X === undefined && w.Y === undefined && w.Z === undefined;
          if (all || w.X !== undefined) { knownX = false; x = 0; }
          if (all || w.Y !== undefined) { knownY = false; y = 0; }
          if (all || w.Z !== undefined) z = 0;
        }
      } else if (letter === 'M') {
        if (number === 82) relE_M83 = false;
        else if (number === 83) relE_M83 = true;
      }
    }

    // G2 (clockwise) / G3 from (x, y) to (nx, ny), centre from I J (relative to the start) or R,
    // swept as Marlin's plan_arc does; Z and E are spread evenly over the chords.
    function arc(clockwise, nx, ny, nz, de, w) {
      let cx, cy;
      if (w.I !== undefined || w.J !== undefined) {
        cx = x + (w.I || 0) * unit;
        cy = y + (w.J || 0) * unit;
      } else if (w.R !== undefined && (nx !== x || ny !== y)) {
        const r = w.R * unit;
        const sign = (clockwise !== (r < 0)) ? -1 : 1;
        const dx = nx - x, dy = ny - y;
        const d = Math.hypot(dx, dy);
        const h2 = (r - 0.5 * d) * (r + 0.5 * d);
        const h = h2 >= 0 ? Math.sqrt(h2) : 0;
        cx = (x + nx) / 2 + sign * h * (-dy / d);
        cy = (y + ny) / 2 + sign * h * (dx / d);
      } else {
        // No centre: a firmware refuses it; draw it as a line so nothing is lost silently.
        if (nx !== x || ny !== y) addSegment(x, y, nx, ny, nz, de > E_EPSILON);
        return;
      }
      const radius = Math.hypot(x - cx, y - cy);
      const a0 = Math.atan2(y - cy, x - cx);
      const a1 = Math.atan2(ny - cy, nx - cx);
      let sweep = a1 - a0;
      sweep = ((sweep % TAU) + TAU) % TAU; // [0, 2π)
      const samePoint = Math.abs(nx - x) < 1e-9 && Math.abs(ny - y) < 1e-9;
      if (clockwise) sweep -= TAU; // [-2π, 0): a clockwise arc back to its start is a full turn
      else if (sweep < 1e-12 && samePoint) sweep = TAU;
      const byLength = Math.ceil((Math.abs(sweep) * radius) / ARC_SEGMENT_MM);
      const byAngle = Math.ceil((Math.abs(sweep) / TAU) * ARC_MIN_SEGMENTS_PER_TURN);
      const n = Math.max(1, Math.min(ARC_MAX_SEGMENTS, Math.max(byLength, byAngle)));
      const z0 = z;
      let px = x, py = y;
      for (let i = 1; i <= n; i++) {
        let qx, qy;
        if (i === n) {
          qx = nx;
          qy = ny;
        } else {
          const a = a0 + (sweep * i) / n;
          qx = cx + radius * Math.cos(a);
          qy = cy + radius * Math.sin(a);
        }
        const qz = z0 + ((nz - z0) * i) / n;
        addSegment(px, py, qx, qy, qz, de / n > E_EPSILON);
        px = qx;
        py = qy;
      }
    }

    if (mode === 'z' && cur && pendingTravels.length) {
      for (const t of pendingTravels) cur.travels.push(t);
      pendingTravels = [];
    }

    const all = emptyBounds();
    for (const layer of layers) {
      const b = emptyBounds();
      for (const s of layer.extrusions) {
        grow(b, s.x0, s.y0);
        grow(b, s.x1, s.y1);
      }
      layer.bounds = finite(b);
      if (layer.bounds) {
        grow(all, b.minX, b.minY);
        grow(all, b.maxX, b.maxY);
      }
    }

    const numbered = mode === 'layer_n';
    for (const p of pauses) {
      let index = -1;
      if (numbered && p.number !== null) index = layers.findIndex((l) => l.number === p.number);
      if (index < 0 && !numbered && p.number !== null && p.position < 0 && p.number < layers.length) index = p.number;
      if (index < 0) index = p.position;
      p.layer = index;
    }
    const first = pauses.find((p) => p.layer >= 0);
    const model = {
      markers: mode,
      layers: layers,
      lines: lineNo,
      preambleSegments: preamble,
      bounds: finite(all),
      meshPauses: pauses.map((p) => ({ line: p.line, text: p.text, layer: p.layer, number: p.number, z: p.z })),
      meshPauseLayer: -1,
      bondingLayer: -1,
      meshBox: null,
    };
    markMeshPause(model, first ? first.layer : -1);
    return model;
  }

  // Makes layer `index` the mesh pause layer (-1: none): the next layer that extrudes bonds
  // through the mesh, and its extrusions' bounds are the mesh area. For a file without a marker
  // whose pause layer is known otherwise (plates[].mesh_pause_after_layer).
  function markMeshPause(model, index) {
    const layers = model.layers;
    for (const l of layers) l.meshPause = l.bonding = false;
    model.meshPauseLayer = index >= 0 && index < layers.length ? index : -1;
    model.bondingLayer = -1;
    model.meshBox = null;
    if (model.meshPauseLayer < 0) return model;
    layers[model.meshPauseLayer].meshPause = true;
    for (let i = model.meshPauseLayer + 1; i < layers.length; i++) {
      if (layers[i].extrusions.length) {
        model.bondingLayer = i;
        layers[i].bonding = true;
        model.meshBox = layers[i].bounds;
        break;
      }
    }
    return model;
  }

  // The index of the layer zipfabd calls `number` (job.layer, a ";LAYER:<n>" value). Files
  // without numbered layers count layers from 0. -1 for a number before the first layer.
  function layerIndexOfNumber(model, number) {
    const layers = (model && model.layers) || [];
    if (!layers.length || number === null || number === undefined || !Number.isFinite(Number(number))) return -1;
    const n = Number(number);
    if (model.markers === 'layer_n') {
      let best = -1;
      for (let i = 0; i < layers.length; i++) {
        if (layers[i].number === n) return i;
        if (layers[i].number < n) best = i;
      }
      return best;
    }
    if (n < 0) return -1;
    return Math.min(layers.length - 1, Math.floor(n));
  }

  // ---------------------------------------------------------------- SVG

  const FEATURE_COLORS = [
    [['external perimeter', 'wall-outer', 'outer_wall', 'outer wall', 'overhang perimeter'], '#c92a2a'],
    [['perimeter', 'wall-inner', 'inner_wall', 'inner wall'], '#e8590c'],
    [['solid infill', 'top solid infill', 'bottom solid infill', 'skin', 'top/bottom', 'top surface', 'bottom surface', 'ironing'], '#3b5bdb'],
    [['internal infill', 'infill', 'fill', 'sparse infill'], '#9c36b5'],
    [['bridge infill', 'bridge', 'internal bridge'], '#1971c2'],
    [['support material', 'support material interface', 'support', 'support-interface', 'support-infill', 'support interface'], '#2b8a3e'],
    [['skirt', 'skirt/brim', 'brim', 'wipe tower', 'prime-tower'], '#5c636a'],
  ];
  const FALLBACK_COLORS = ['#d9480f', '#0c8599', '#862e9c', '#5f3dc4', '#a61e4d', '#2f9e44', '#e67700'];
  const EXTRUSION_COLOR = '#d9480f';

  function featureColor(name) {
    if (name === null || name === undefined || name === '') return EXTRUSION_COLOR;
    const key = String(name).toLowerCase();
    for (const [names, color] of FEATURE_COLORS) if (names.includes(key)) return color;
    let h = 0;
    for (let i = 0; i < key.length; i++) h = (h * 31 + key.charCodeAt(i)) >>> 0;
    return FALLBACK_COLORS[h % FALLBACK_COLORS.length];
  }

  function xml(text) {
    return String(text)
      .replace(/&/g, '&amp;')
      .replace(/</g, '&lt;')
      .replace(/>/g, '&gt;')
      .replace(/"/g, '&quot;')
      .replace(/'/g, '&#39;');
  }

  function fmt(v) {
    const r = Math.round(v * 100) / 100;
    return String(r === 0 ? 0 : r); // never "-0"
  }

  // One path's "d" for segments; Y is flipped (G-code Y grows away from the viewer, SVG's down).
  function pathData(segments, depth) {
    let out = '';
    let last = '';
    for (const s of segments) {
      const a = fmt(s.x0) + ' ' + fmt(depth - s.y0);
      const b = fmt(s.x1) + ' ' + fmt(depth - s.y1);
      if (a !== last) out += 'M' + a;
      out += 'L' + b;
      last = b;
    }
    return out;
  }

  function boxOf(box) {
    if (!box) return null;
    if (Array.isArray(box) && box.length === 4) box = { minX: box[0], minY: box[1], maxX: box[2], maxY: box[3] };
    const b = {
      minX: Math.min(Number(box.minX), Number(box.maxX)),
      minY: Math.min(Number(box.minY), Number(box.maxY)),
      maxX: Math.max(Number(box.minX), Number(box.maxX)),
      maxY: Math.max(Number(box.minY), Number(box.maxY)),
    };
    return [b.minX, b.minY, b.maxX, b.maxY].every(Number.isFinite) ? b : null;
  }

  function layerSvg(model, layerIndex, options) {
    const o = options || {};
    const W = Number(o.bedWidth) > 0 ? Number(o.bedWidth) : 250;
    const D = Number(o.bedDepth) > 0 ? Number(o.bedDepth) : 210;
    const id = String(o.id || 'zfl').replace(/[^A-Za-z0-9_-]/g, '_');
    const layers = (model && model.layers) || [];
    const layer = layerIndex >= 0 && layerIndex < layers.length ? layers[layerIndex] : null;
    const showTravels = o.travels !== false;
    const showPrevious = o.previous !== false;
    const byFeature = !!o.features;

    const isPause = !!(layer && model.meshPauseLayer === layerIndex);
    const isBonding = !!(layer && model.bondingLayer === layerIndex);
    const mesh = isPause || isBonding ? boxOf(o.meshBox) || boxOf(model.meshBox) : null;

    // The view: the whole bed, or (zoom) the part and the mesh with a margin, inside the bed's frame.
    let vx = 0, vy = 0, vw = W, vh = D;
    if (o.zoom && model && model.bounds) {
      const b = { ...model.bounds };
      if (mesh) {
        b.minX = Math.min(b.minX, mesh.minX); b.minY = Math.min(b.minY, mesh.minY);
        b.maxX = Math.max(b.maxX, mesh.maxX); b.maxY = Math.max(b.maxY, mesh.maxY);
      }
      const margin = Math.max(4, 0.08 * Math.max(b.maxX - b.minX, b.maxY - b.minY));
      const x0 = Math.max(-2, b.minX - margin), x1 = Math.min(W + 2, b.maxX + margin);
      const y0 = Math.max(-2, b.minY - margin), y1 = Math.min(D + 2, b.maxY + margin);
      if (x1 > x0 && y1 > y0) {
        vx = x0; vw = x1 - x0;
        vy = D - y1; vh = y1 - y0;
      }
    }
    const size = Math.max(vw, vh);
    const ew = Math.max(0.45, size / 500); // extrusion width, mm
    const pad = size * 0.01;

    const label = layer
      ? 'layer ' + (layer.number !== null && layer.number !== undefined ? layer.number : layerIndex) + ', ' + (layerIndex + 1) + ' of ' + layers.length
      : 'no layer';
    const parts = [];
    parts.push(
      '<svg xmlns="http://www.w3.org/2000/svg" viewBox="' +
        [vx - pad, vy - pad, vw + 2 * pad, vh + 2 * pad].map(fmt).join(' ') +
        '" preserveAspectRatio="xMidYMid meet" role="img" aria-label="' + xml(label) + '">'
    );
    if (mesh) {
      const step = fmt(Math.max(2, size / 60));
      parts.push(
        '<defs><pattern id="' + id + '-hatch" patternUnits="userSpaceOnUse" width="' + step + '" height="' + step +
          '" patternTransform="rotate(45)"><line x1="0" y1="0" x2="0" y2="' + step +
          '" stroke="#0b7285" stroke-width="' + fmt(Math.max(0.4, size / 300)) + '" stroke-opacity="0.7"/></pattern></defs>'
      );
    }
    parts.push(
      '<rect class="bed" x="0" y="0" width="' + fmt(W) + '" height="' + fmt(D) +
        '" fill="#ffffff" stroke="#8d96a0" stroke-width="' + fmt(Math.max(0.4, size / 350)) + '"/>'
    );
    let grid = '';
    for (let gx = 50; gx < W; gx += 50) grid += 'M' + fmt(gx) + ' 0V' + fmt(D);
    for (let gy = 50; gy < D; gy += 50) grid += 'M0 ' + fmt(D - gy) + 'H' + fmt(W);
    if (grid) parts.push('<path class="grid" d="' + grid + '" fill="none" stroke="#e3e7ec" stroke-width="' + fmt(Math.max(0.3, size / 600)) + '"/>');

    const meshSvg = () => {
      if (!mesh) return;
      const x = mesh.minX, y = D - mesh.maxY, w = mesh.maxX - mesh.minX, h = mesh.maxY - mesh.minY;
      parts.push(
        '<rect class="mesh" x="' + fmt(x) + '" y="' + fmt(y) + '" width="' + fmt(w) + '" height="' + fmt(h) +
          '" fill="url(#' + id + '-hatch)" fill-opacity="' + (isPause ? '0.85' : '0.6') + '" stroke="#0b7285" stroke-width="' +
          fmt(Math.max(0.5, size / 250)) + '" stroke-dasharray="' + fmt(size / 80) + ' ' + fmt(size / 160) + '"/>'
      );
      const fs = Math.max(3, size / 22);
      parts.push(
        '<text class="mesh-label" x="' + fmt(x + w / 2) + '" y="' + fmt(Math.max(vy + fs, y - fs * 0.3)) +
          '" text-anchor="middle" font-family="sans-serif" font-weight="bold" font-size="' + fmt(fs) +
          '" fill="#0b7285">mesh</text>'
      );
    };

    if (layer) {
      if (showPrevious) {
        let p = layerIndex - 1;
        while (p >= 0 && layers[p].extrusions.length === 0) p--;
        if (p >= 0) {
          parts.push('<path class="previous" d="' + pathData(layers[p].extrusions, D) + '" fill="none" stroke="#cdd3da" stroke-width="' + fmt(ew) + '" stroke-linecap="round" stroke-linejoin="round"/>');
        }
      }
      if (isBonding) meshSvg(); // the bonding layer is printed onto the mesh
      if (showTravels && layer.travels.length) {
        parts.push('<path class="travel" d="' + pathData(layer.travels, D) + '" fill="none" stroke="#74a9e8" stroke-width="' + fmt(ew / 3) + '" stroke-linecap="round"/>');
      }
      if (layer.extrusions.length) {
        if (byFeature) {
          const groups = new Map();
          for (const s of layer.extrusions) {
            const key = s.type === null || s.type === undefined ? '' : s.type;
            if (!groups.has(key)) groups.set(key, []);
            groups.get(key).push(s);
          }
          for (const [name, segs] of groups) {
            parts.push(
              '<path class="extrusion" data-feature="' + xml(name) + '" d="' + pathData(segs, D) + '" fill="none" stroke="' +
                featureColor(name) + '" stroke-width="' + fmt(ew) + '" stroke-linecap="round" stroke-linejoin="round"/>'
            );
          }
        } else {
          parts.push('<path class="extrusion" d="' + pathData(layer.extrusions, D) + '" fill="none" stroke="' + EXTRUSION_COLOR + '" stroke-width="' + fmt(ew) + '" stroke-linecap="round" stroke-linejoin="round"/>');
        }
      }
      if (isPause) meshSvg(); // the mesh is laid on top of the pause layer
    }
    parts.push('</svg>');
    return parts.join('');
  }

  return {
    parse: parse,
    layerSvg: layerSvg,
    layerIndexOfNumber: layerIndexOfNumber,
    markMeshPause: markMeshPause,
    featureColor: featureColor,
    escapeXml: xml,
  };
});
