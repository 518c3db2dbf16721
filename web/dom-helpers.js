/*
 * dom-helpers.js: small DOM helpers for the page's render code. el() builds an element from
 * props and children (text always through textContent or text nodes); the set*() helpers touch
 * the DOM only when the value changes.
 */

export function el(tag, props, ...children) {
  const e = document.createElement(tag);
  if (props) {
    for (const key of Object.keys(props)) {
      const v = props[key];
      if (v === null || v === undefined || v === false) continue;
      if (key === 'class') e.className = v;
      else if (key === 'text') e.textContent = String(v);
      else if (key === 'testid') e.setAttribute('data-testid', v);
      else if (key.startsWith('on') && typeof v === 'function') e.addEventListener(key.slice(2), v);
      else e.setAttribute(key, v === true ? '' : String(v));
    }
  }
  for (const c of children) {
    if (c === null || c === undefined || c === false) continue;
    e.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
  return e;
}

export function setText(e, text) {
  const t = text === null || text === undefined ? '' : String(text);
  if (e.textContent !== t) e.textContent = t;
}

export function show(e, visible) {
  if (e.hidden === !!visible) e.hidden = !visible;
}

export function setClass(e, name, on) {
  e.classList.toggle(name, !!on);
}

export function setAttr(e, name, value) {
  if (value === null || value === undefined || value === false) {
    if (e.hasAttribute(name)) e.removeAttribute(name);
  } else {
    const v = value === true ? '' : String(value);
    if (e.getAttribute(name) !== v) e.setAttribute(name, v);
  }
}
